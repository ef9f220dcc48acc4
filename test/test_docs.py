#!/usr/bin/env python3
"""scripts/docs on pages of its own: a table as its CSV prints it passes --check; a wrong figure, a missing CSV, an
unknown printer, an unclosed marker and a broken link fail it naming the page and line; scripts/docs rewrites a
wrong table into the one --check accepts. Run by scripts/test before the build (Python 3 standard library only)."""
import os
import subprocess
import sys
import tempfile
import unittest

DOCS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts", "docs")
CSV = ("method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm\n"
       "lbs,long_sleeves,10111,0.0802,0.00009,0.66503\n")


def run(*args):
    p = subprocess.run([sys.executable, DOCS, *args], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


class DocsCheck(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.csv = os.path.join(self.dir.name, "bench.csv")
        with open(self.csv, "w") as f:
            f.write(CSV)
        code, out = run("--print", "bench", self.csv)
        self.assertEqual(code, 0, out)
        self.table = out.rstrip("\n")

    def tearDown(self):
        self.dir.cleanup()

    def page(self, body):
        path = os.path.join(self.dir.name, "page.md")
        with open(path, "w") as f:
            f.write(body)
        return path

    def marked(self, spec, table):
        return f"# A page\n\nText.\n\n<!-- table: {spec} -->\n\n{table}\n\n<!-- end table -->\n\nMore text.\n"

    def test_a_table_as_its_csv_prints_it_passes(self):
        code, out = run("--check", self.page(self.marked(f"bench {self.csv}", self.table)))
        self.assertEqual(code, 0, out)

    def test_a_wrong_figure_fails_naming_the_line_and_is_rewritten(self):
        wrong = self.table.replace("0.080", "0.081")
        self.assertNotEqual(wrong, self.table)
        path = self.page(self.marked(f"bench {self.csv}", wrong))
        code, out = run("--check", path)
        self.assertEqual(code, 1, out)
        self.assertIn("page.md:9:", out)  # the table's data row
        self.assertEqual(run(path)[0], 0)
        self.assertEqual(run("--check", path)[0], 0)
        with open(path) as f:
            self.assertIn(self.table, f.read())

    def test_a_csv_that_changed_fails(self):
        path = self.page(self.marked(f"bench {self.csv}", self.table))
        with open(self.csv, "a") as f:
            f.write("lbs,trousers,4748,0.0459,0.00004,0.00014\n")
        code, out = run("--check", path)
        self.assertEqual(code, 1, out)

    def test_a_missing_csv_fails_naming_it(self):
        missing = os.path.join(self.dir.name, "gone.csv")
        code, out = run("--check", self.page(self.marked(f"bench {missing}", self.table)))
        self.assertEqual(code, 1, out)
        self.assertIn("gone.csv does not exist", out)
        self.assertIn("page.md:5:", out)

    def test_an_unknown_printer_and_an_unclosed_marker_fail(self):
        code, out = run("--check", self.page(self.marked(f"nosuch {self.csv}", self.table)))
        self.assertEqual(code, 1, out)
        self.assertIn("unknown printer", out)
        code, out = run("--check", self.page(f"<!-- table: bench {self.csv} -->\n{self.table}\n"))
        self.assertEqual(code, 1, out)
        self.assertIn("without", out)

    def test_a_marker_split_over_two_lines_fails(self):
        # Split, it is no marker at all: the table under it would be typed and go stale unnoticed.
        code, out = run("--check", self.page(f"<!-- table: bench\n{self.csv} -->\n\n{self.table}\n\n<!-- end table -->\n"))
        self.assertEqual(code, 1, out)
        self.assertIn("not closed by '-->' on its line", out)

    def test_a_marker_in_a_code_block_is_not_a_table(self):
        code, out = run("--check", self.page("# A page\n\n```\n<!-- table: PRINTER FILE -->\n<!-- end table -->\n```\n"))
        self.assertEqual(code, 0, out)

    def test_a_broken_link_or_anchor_fails(self):
        code, out = run("--check", self.page("# A page\n\nSee [there](nowhere.md).\n"))
        self.assertEqual(code, 1, out)
        self.assertIn("nowhere.md does not exist", out)
        code, out = run("--check", self.page("# A page\n\nSee [here](#a-page) and [there](#no-such-heading).\n"))
        self.assertEqual(code, 1, out)
        self.assertIn("no-such-heading", out)
        self.assertNotIn("#a-page", out)

    def test_a_long_prose_line_fails(self):
        code, out = run("--check", self.page("# A page\n\n" + "word " * 30 + "\n"))
        self.assertEqual(code, 1, out)
        self.assertIn("page.md:3:", out)


if __name__ == "__main__":
    unittest.main(verbosity=1)
