"""The Jupyter kernel for JointLang (``python -m jointlang_kernel``); see ``kernel.py``."""
