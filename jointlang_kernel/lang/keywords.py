"""Reserved words of JointLang (the kernel's completer and lexer use them too)."""

TYPE_KEYWORDS = frozenset({"int", "double", "string", "matrix", "void"})
CONTROL_KEYWORDS = frozenset({"if", "else", "while", "do", "for", "break", "continue", "return"})
QUALIFIER_KEYWORDS = frozenset({"const"})
KEYWORDS = TYPE_KEYWORDS | CONTROL_KEYWORDS | QUALIFIER_KEYWORDS

# C words a student may reach for; they are not part of JointLang, and messages say what to use.
C_ONLY_WORDS = {
    "float": "use 'double' for real numbers",
    "char": "use 'string' for text",
    "bool": "use 'int' (0 is false, anything else is true)",
    "long": "use 'int'",
    "short": "use 'int'",
    "unsigned": "use 'int'",
    "switch": "use 'if' / 'else if' / 'else'",
}

# MATLAB words a student may reach for (not reserved: 'end' can still name a variable); a
# program that fails to parse around one is told the JointLang way.
MATLAB_WORDS = {
    "elseif": "write 'else if (...) { ... }' as in C",
    "end": "JointLang closes a block with '}' (and opens it with '{' after 'if (...)', 'for (...)', "
           "'while (...)' or a function's parameters)",
    "function": "write a function as in C, its return type first: 'double f(double x) { return 2 * x; }'",
}
