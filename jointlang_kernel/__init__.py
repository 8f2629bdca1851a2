"""JointLang: joint-level robot programming in a C language with MATLAB matrix syntax."""

__version__ = "0.1.0"
