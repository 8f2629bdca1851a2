"""Reserved words of JointLang, each declared once with the line Shift-Tab and %help show for it
(the parser, the checker, the kernel's completer and highlighter read them from here)."""

#: The value types.
TYPE_KEYWORD_DOCS = {
    "int": "int: the integer type, e.g. 'int n = 3;'.",
    "double": "double: the real-number type, e.g. 'double t = 2.5;'.",
    "string": "string: the text type, e.g. 'string s = \"hi\";'.",
    "matrix": "matrix: a 2-D matrix of doubles in MATLAB syntax, e.g. 'matrix A = [1 2; 3 4];'.",
    "void": "void: the return type of a function that returns nothing.",
}
#: The statement words (C's control flow).
CONTROL_KEYWORD_DOCS = {
    "if": "if (condition) { ... } else { ... }: run a block when the condition is non-zero.",
    "else": "else: the block an 'if' runs when its condition is zero.",
    "while": "while (condition) { ... }: repeat the block while the condition is non-zero.",
    "do": "do { ... } while (condition);: run the block once, then again while the condition is non-zero.",
    "for": "for (init; condition; step) { ... }: C's counting loop.",
    "break": "break: leave the innermost loop.",
    "continue": "continue: go on with the next iteration of the innermost loop.",
    "return": "return value;: leave the function, giving its result.",
}
#: The qualifiers.
QUALIFIER_KEYWORD_DOCS = {
    "const": "const: a variable or parameter that cannot be assigned after its declaration, e.g. 'const double g = 9.81;'.",
}
KEYWORD_DOCS = {**TYPE_KEYWORD_DOCS, **CONTROL_KEYWORD_DOCS, **QUALIFIER_KEYWORD_DOCS}

TYPE_KEYWORDS = frozenset(TYPE_KEYWORD_DOCS)
CONTROL_KEYWORDS = frozenset(CONTROL_KEYWORD_DOCS)
QUALIFIER_KEYWORDS = frozenset(QUALIFIER_KEYWORD_DOCS)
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
