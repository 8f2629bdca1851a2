"""The JointLang language: parser, checker, compiler, run time and the Interpreter that ties them."""
