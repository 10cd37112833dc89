"""Generated blocks of the README (silostudy.readme, `silostudy splice`)."""
import pytest

from silostudy.cli import main
from silostudy.io import write_text
from silostudy.readme import splice

DOC = "# Title\n\ntext\n<!-- t:begin -->\nold table\n<!-- t:end -->\nafter\n"


def test_the_block_is_replaced_and_the_rest_kept():
    out = splice(DOC, "t", "| a | b |\n|---|---|\n")
    assert out == "# Title\n\ntext\n<!-- t:begin -->\n| a | b |\n|---|---|\n<!-- t:end -->\nafter\n"
    assert splice(out, "t", "| a | b |\n|---|---|") == out        # idempotent


def test_a_missing_marker_is_named():
    with pytest.raises(ValueError, match="block 'u'.*missing: <!-- u:begin -->, <!-- u:end -->"):
        splice(DOC, "u", "x")


def test_the_command_writes_the_file_and_refuses_a_bad_block(tmp_path, capsys):
    doc, src = tmp_path / "README.md", tmp_path / "table.md"
    doc.write_text(DOC)
    src.write_text("new\n")
    assert main(["splice", str(doc), "--block", "t", "--from", str(src)]) == 0
    assert "<!-- t:begin -->\nnew\n<!-- t:end -->" in doc.read_text()
    assert main(["splice", str(doc), "--block", "zz", "--from", str(src)]) == 2
    assert "block 'zz'" in capsys.readouterr().err


def test_a_text_output_that_fails_to_write_leaves_the_old_file_and_no_partial(tmp_path):
    doc = tmp_path / "README.md"
    write_text(DOC, doc)
    assert doc.read_text() == DOC and not list(tmp_path.glob("*.partial"))
    with pytest.raises(UnicodeEncodeError):       # a lone surrogate fails mid-write, in UTF-8
        write_text("new text, then \udc80", doc)
    assert doc.read_text() == DOC                 # a direct write would have truncated it
    assert not list(tmp_path.glob("*.partial"))
