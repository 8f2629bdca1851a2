from jointlang_kernel.kernel.app import main

main()
