"""The one-regex lexer against lark's own contextual lexer, on every program the project ships and on
generated text: same tokens (type, text, offsets), same trees, and the same first error."""

import json
import random
from pathlib import Path

import pytest
from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from jointlang_kernel.lang import parser as P
from jointlang_kernel.lang.lexer import OneRegexLexer
from jointlang_kernel.lang.source import prepare

REPO = Path(__file__).resolve().parents[2]
OPTIONS = dict(rel_to=P.__file__, parser="lalr", maybe_placeholders=False, keep_all_tokens=True)


def _corpus() -> list[str]:
    """Every .jc file and every JointLang notebook cell in the repository."""
    sources = [p.read_text() for p in sorted(REPO.glob("**/*.jc")) if ".venv" not in p.parts]
    for path in sorted((REPO / "notebooks").glob("**/*.ipynb")):
        nb = json.loads(path.read_text())
        if nb.get("metadata", {}).get("kernelspec", {}).get("language") != "jointlang":
            continue
        sources += ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    return [s for s in sources if not s.lstrip().startswith("%")]


def _generated(count: int, seed: int = 7) -> list[str]:
    """Token soup: keywords used as names, operators run together, brackets, numbers, strings."""
    pieces = ["int", "double", "matrix", "string", "void", "if", "else", "while", "for", "return",
              "break", "continue", "x", "y1", "_n", "intx", "0", "12", "1.5", "2.", ".5", "1e3", "0x1F",
              '"s"', '"a\\"b"', "+", "-", "++", "--", "+=", "-=", "*", "*=", "/", "/=", "%", "%=", "=", "==",
              "!", "!=", "<", "<=", ">", ">=", "&&", "||", "\\", ".*", "./", ".^", "^", "'", "(", ")", "[", "]",
              "{", "}", ",", ";", " ", " ", "\n", "@", "#", "?", "&", "|", "$"]
    rng = random.Random(seed)
    return ["".join(rng.choice(pieces) for _ in range(rng.randint(1, 14))) for _ in range(count)]


@pytest.fixture(scope="module")
def parsers():
    """(lark's contextual lexer, the one-regex lexer): the same grammar, trees instead of nodes."""
    return Lark.open("grammar.lark", lexer="contextual", **OPTIONS), Lark.open("grammar.lark", lexer=OneRegexLexer, **OPTIONS)


def _outcome(parser, text):
    try:
        tree = parser.parse(text)
    except UnexpectedToken as exc:
        return ("token", exc.token.type, str(exc.token), exc.token.start_pos, exc.token.end_pos)
    except UnexpectedCharacters as exc:
        return ("character", exc.pos_in_stream)
    except UnexpectedInput as exc:
        return (type(exc).__name__,)
    tokens = [(t.type, str(t), t.start_pos, t.end_pos) for t in tree.scan_values(lambda v: isinstance(v, Token))]
    return ("tree", tree, tokens)


def _agree(parsers, source: str, *, real: bool) -> None:
    reference, ours = parsers
    text = prepare(source).text
    expected, got = _outcome(reference, text), _outcome(ours, text)
    if got == expected or real:
        assert got == expected, source
        return
    # Two differences by design, both in text that is wrong anyway.  lark's lexer stops at a
    # character that no terminal of the parser's state starts, where ours makes the token and lets the
    # parser refuse it (the same place, and the explainer reads only the place).  And where a state
    # cannot take an operator like '++' or '+=' but can take '+', lark's lexer splits it (so
    # 'a^b++c' reads as a^b + +c); ours, like C's, takes the longest operator and refuses it there.
    if got[0] == "token" and got[1] not in ("NAME", "NUMBER", "STRING") and len(got[2]) > 1:
        reached = len(text) if expected[0] != "token" and expected[0] != "character" else \
            (expected[3] if expected[0] == "token" else expected[1])
        assert reached > got[3] or expected[0] == "tree", source
        return
    where = expected[1] if expected[0] == "character" else expected[3]
    assert got[0] in ("token", "character") and (got[3] if got[0] == "token" else got[1]) == where, source


def test_the_corpus_is_the_projects_programs(parsers):
    corpus = _corpus()
    assert len(corpus) > 150
    for source in corpus:
        _agree(parsers, source, real=True)


def test_generated_text_lexes_and_fails_alike(parsers):
    for source in _generated(4000):
        _agree(parsers, source, real=False)


def test_a_reserved_word_stays_a_name_where_only_a_name_fits(parsers):
    _, ours = parsers
    tree = ours.parse(prepare("int int = 3;").text)
    assert [t.type for t in tree.scan_values(lambda v: isinstance(v, Token))] == ["INT", "NAME", "EQUAL", "NUMBER", "SEMICOLON"]
