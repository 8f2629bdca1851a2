"""The corpus of bad programs: each file's first line says the exact first error it must give."""

from pathlib import Path

import pytest

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.interpreter import Interpreter

CORPUS = sorted((Path(__file__).parent / "bad_programs").glob("*.jc"))
PREFIX = "// expect: "


def test_corpus_is_not_empty():
    assert len(CORPUS) >= 40


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_bad_program_gives_its_expected_first_error(path):
    source = path.read_text()
    first = source.splitlines()[0]
    assert first.startswith(PREFIX), f"{path.name} has no '{PREFIX}' header"
    expected = f"{path.name}:{first[len(PREFIX):]}"
    with pytest.raises(JointLangError) as info:
        Interpreter(write=lambda s: None).execute(source, path.name)
    err = info.value
    assert err.headline() == expected
    rendered = err.render().splitlines()
    assert rendered[0] == expected
    assert len(rendered) >= 3 and rendered[2].strip().startswith("| ") and "^" in rendered[2]
