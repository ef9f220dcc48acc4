#!/usr/bin/python3
"""scripts/rooms on trees of its own: a function of 150 lines passes and one of 151 fails, naming its first line;
a lambda or a block inside a function does not end it, a "{" in a string or comment opens nothing, a long class
body of short methods passes, and a source over 500 lines fails (a checker that counted a class as a function, ended
a function at a lambda's brace, or counted braces in strings fails one of these)."""
from script_trees import tree, run as run_script


def run(root):
    return run_script("rooms", root)


def function(name, lines, body_line="  x += 1;\n"):
    """A function of `lines` lines in all, its head and closing brace included."""
    return f"int {name}(int x) {{\n" + body_line * (lines - 2) + "}\n"


def main():
    r = run(tree({"src/a.cpp": "\n" + function("f", 150)}))
    assert r.returncode == 0, r.stdout
    r = run(tree({"src/a.cpp": "\n" + function("f", 151)}))
    assert r.returncode == 1 and "src/a.cpp:2: a function of 151 lines" in r.stdout, r.stdout
    inner = "  auto g = [&](int y) {\n    return y;\n  };\n  if (x) {\n    x = 0;\n  }\n"
    r = run(tree({"src/a.cpp": "int f(int x) {\n" + inner + "  x += 1;\n" * 145 + "}\n"}))
    assert r.returncode == 1 and "a function of 153 lines" in r.stdout, r.stdout
    quoted = '  const char* s = "}}";  // }\n  char c = \'}\';  /* } */\n'
    r = run(tree({"src/a.cpp": "int f(int x) {\n" + quoted + "  x += 1;\n" * 150 + "}\n"}))
    assert r.returncode == 1 and "a function of 154 lines" in r.stdout, r.stdout
    methods = "".join("  int m%d() const {\n    return %d;\n  }\n" % (k, k) for k in range(60))
    r = run(tree({"include/c.h": "struct C {\n" + methods + "};\n"}))
    assert r.returncode == 0, r.stdout
    r = run(tree({"src/b.cpp": "// x\n" * 501}))
    assert r.returncode == 1 and "src/b.cpp: 501 lines (at most 500)" in r.stdout, r.stdout
    r = run(tree({"test/t.cpp": "// x\n" * 700, "README.md": "x\n" * 201}))
    assert r.returncode == 1 and "README.md: 201 lines" in r.stdout and "t.cpp" not in r.stdout, r.stdout
    print("test_rooms: 7 cases ok")


if __name__ == "__main__":
    main()
