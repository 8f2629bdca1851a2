"""Pygments lexer for JointLang, so nbconvert's HTML, Sphinx and the kernel's own
rich output highlight cells the way the notebook does.

It is registered as the ``jointlang`` lexer through the ``pygments.lexers`` entry
point in ``pyproject.toml``. It imports nothing from the language package so that
highlighting a document does not load the interpreter; ``tests/kernel`` checks
that the word lists here cover the language's keywords and built-ins.
"""

from __future__ import annotations

from pygments.lexer import RegexLexer, bygroups, words
from pygments.token import Comment, Keyword, Name, Number, Operator, Punctuation, String, Text, Whitespace

__all__ = ["JointLangLexer", "KEYWORD_WORDS", "TYPE_WORDS", "BUILTIN_WORDS", "CONSTANT_WORDS"]

#: Reserved words of the statement language (C's control flow).
KEYWORD_WORDS = ("if", "else", "while", "for", "break", "continue", "return")

#: The value types.
TYPE_WORDS = ("int", "double", "string", "matrix", "void")

#: Literal constants.
CONSTANT_WORDS = ("pi",)

#: Built-in functions: the standard library (with the printf/disp/assert special forms)
#: and the robot interface.
BUILTIN_WORDS = (
    "printf", "disp", "assert",
    "abs", "sqrt", "exp", "log", "log10", "pow", "fmod", "floor", "ceil", "round", "min", "max",
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2",
    "sind", "cosd", "tand", "asind", "acosd", "atand", "atan2d", "deg2rad", "rad2deg",
    "zeros", "ones", "eye", "rows", "cols", "inv", "det", "transpose", "norm",
    "check", "checkBetween", "checkAngle", "checkMatrix", "checkRun",
    "PushJointPoly", "StartTimer", "StopTimerAt", "Wait", "GetTime", "GetJointAngle",
    "GetJointVelocity", "GetHandPosition", "NumJoints", "SetJointAngle", "Trace", "Plot", "ExportM",
    "PlaceBox", "PlaceCylinder", "PlaceObstacle", "GetObjectPosition", "GetCameraImage", "GetCameraMatrix",
    "PixelToTable", "Threshold", "Label", "NumRegions", "RegionArea", "RegionCentroid", "RegionOrientation",
    "Conv2", "ImShow", "Grip", "Holding", "GetObjectYaw", "EndRun", "GetRunHand", "StudentSeed",
)


class JointLangLexer(RegexLexer):
    """Lexer for JointLang cells and ``.jc`` files (C statements, MATLAB matrices, ``%`` magics)."""

    name = "JointLang"
    aliases = ["jointlang", "jc"]
    filenames = ["*.jc"]
    mimetypes = ["text/x-jointlang"]
    url = "https://github.com/jointlang/jointlang"

    tokens = {
        "root": [
            # a magic line: `%name args` at the start of a line
            (r"^([ \t]*)(%[A-Za-z_]\w*)([^\n]*)", bygroups(Whitespace, Keyword.Pseudo, Text)),
            (r"\n", Whitespace),
            (r"[ \t\r\f\v]+", Whitespace),
            (r"//[^\n]*", Comment.Single),
            (r"/\*", Comment.Multiline, "comment"),
            (r"#[^\n]*", Comment.Preproc),
            (r'"', String.Double, "string"),
            (r"(\d+\.\d*|\.\d+)([eE][+-]?\d+)?", Number.Float),
            (r"\d+[eE][+-]?\d+", Number.Float),
            (r"0[xX][0-9a-fA-F]+", Number.Hex),
            (r"\d+", Number.Integer),
            (words(KEYWORD_WORDS, suffix=r"\b"), Keyword),
            (words(TYPE_WORDS, suffix=r"\b"), Keyword.Type),
            (words(CONSTANT_WORDS, suffix=r"\b"), Keyword.Constant),
            (words(BUILTIN_WORDS, suffix=r"\b"), Name.Builtin),
            (r"[A-Za-z_]\w*(?=\s*\()", Name.Function),
            (r"[A-Za-z_]\w*", Name),
            (r"\.\*|\./|\.\^|\.'|==|!=|<=|>=|&&|\|\||\+\+|--|[-+*/%^=<>!&|~:']", Operator),
            (r"[()\[\]{};,.]", Punctuation),
            (r".", Text),
        ],
        "comment": [
            (r"[^*]+", Comment.Multiline),
            (r"\*/", Comment.Multiline, "#pop"),
            (r"\*", Comment.Multiline),
        ],
        "string": [
            (r'\\.', String.Escape),
            (r'%[-+ #0]*\d*(\.\d+)?[diouxXeEfFgGsc%]', String.Interpol),
            (r'[^"\\%\n]+', String.Double),
            (r"%", String.Double),
            (r'"', String.Double, "#pop"),
            (r"\n", String.Double, "#pop"),
        ],
    }
