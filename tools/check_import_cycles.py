#!/usr/bin/env python3
"""Fail on import cycles between the modules of the Rust crates and of the Python package.

    python3 tools/check_import_cycles.py                       # core/src, fmu/src, verification/animal_gaits_verify
    python3 tools/check_import_cycles.py --rust DIR --python DIR   # other trees (repeatable)

A module is a file. Module A depends on module B when A names an item that B defines:

* Rust: every `use crate::...`, `use super::...`, `use self::...` and `use child::...` (a child module in
  scope) of A, also inside functions and inline modules, and every `crate::a::b` / `super::a` path written
  in A's code (and `child::item` paths to A's child modules). `mod x;` lines only build the module
  tree (which file is which module), and `pub use` re-exports make a facade: a path through a re-export is followed to the file that defines the item, so
  `use crate::RobotConfig` depends on robot/config.rs, not on lib.rs. Each crate root (src/lib.rs,
  src/main.rs, src/bin/*.rs, src/bin/*/main.rs) is its own graph; other crates (std, nalgebra, the core
  crate seen from the FMU) are outside it.
* Python: every `import` and `from ... import` of the package's own modules, at any depth (imports inside
  functions count: they only defer a cycle). `from .pkg import name` depends on pkg.name if that is a
  module, else on pkg.

Exit status: 0 no cycle, 1 a cycle (each printed as `a -> b -> ... -> a`), 2 bad arguments.
Standard library only.
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
DEFAULT_RUST = ("core/src", "fmu/src")
DEFAULT_PYTHON = ("verification/animal_gaits_verify",)

# ---- Rust ------------------------------------------------------------------------------------------

_ITEM = re.compile(r"\b(?:fn|struct|enum|union|const|static|type|trait|mod)\s+([A-Za-z_][A-Za-z0-9_]*)"
                   r"|\bmacro_rules!\s*([A-Za-z_][A-Za-z0-9_]*)")
_MOD_DECL = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?mod\s+([A-Za-z_][A-Za-z0-9_]*)\s*;", re.M)
_USE = re.compile(r"\b(pub(?:\([^)]*\))?\s+)?use\s+([^;]+);")
_CHAR = re.compile(r"'(?:\\u\{[0-9a-fA-F]+\}|\\x[0-9a-fA-F]{2}|\\.|[^\\'\n])'")
_QUALIFIED = re.compile(r"(?<![A-Za-z0-9_:])((?:crate|super|self)(?:::[A-Za-z_][A-Za-z0-9_]*)+)")


def strip_rust(text: str) -> str:
    """The code without comments, string and char literals (their bytes blanked, newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 8]) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            hashes = re.match(r'r(#*)"', text[i:]).group(1)
            end = text.find('"' + hashes, i + 2 + len(hashes))
            j = n if end < 0 else end + 1 + len(hashes)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append(re.sub(r"[^\n]", " ", text[i:j + 1]))
            i = j + 1
        elif c == "'" and (m := _CHAR.match(text, i)):
            out.append(" " * (m.end() - i))
            i = m.end()
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand_use_tree(tree: str) -> list[tuple[list[str], str | None]]:
    """`a::{b, c::{d, e as f}, self}` -> [([a, b], None), ([a, c, d], None), ([a, c, e], f), ([a], None)];
    a glob path ends in `*`."""
    tree = re.sub(r"\s+", "", re.sub(r"\s+as\s+", "@", tree.strip()))

    def parse(s: str, prefix: list[str]) -> list[tuple[list[str], str | None]]:
        parts, depth, start = [], 0, 0
        for k, ch in enumerate(s):
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            elif ch == "," and depth == 0:
                parts.append(s[start:k])
                start = k + 1
        parts.append(s[start:])
        out = []
        for part in filter(None, parts):
            brace = part.find("{")
            if brace >= 0:
                head = [x for x in part[:brace].split("::") if x]
                out += parse(part[brace + 1:part.rindex("}")], prefix + head)
                continue
            written, _, alias = part.partition("@")
            path = prefix + [x for x in written.split("::") if x]
            if path and path[-1] == "self":
                path = path[:-1]
            if path:
                out.append((path, alias or None))
        return out

    return parse(tree, [])


@dataclass
class RustModule:
    path: tuple[str, ...]              # module path from the crate root, () for the root
    file: Path
    code: str = ""
    items: set[str] = field(default_factory=set)
    children: dict[str, "RustModule"] = field(default_factory=dict)
    # name -> the path it re-exports (`pub use a::b::Name`), relative to this module
    reexports: dict[str, list[str]] = field(default_factory=dict)
    glob_reexports: list[list[str]] = field(default_factory=list)


class RustCrate:
    def __init__(self, root_file: Path, base: Path):
        self.base = base
        self.root_file = root_file
        self.modules: dict[tuple[str, ...], RustModule] = {}
        self._load((), root_file, root_file.parent)

    def name(self, module: RustModule) -> str:
        return str(module.file.relative_to(self.base))

    def _load(self, path: tuple[str, ...], file: Path, child_dir: Path) -> None:
        module = RustModule(path, file)
        module.code = strip_rust(file.read_text(encoding="utf-8"))
        self.modules[path] = module
        module.items = {a or b for a, b in _ITEM.findall(module.code)}
        for public, tree in _USE.findall(module.code):
            if public:
                for target, alias in expand_use_tree(tree):
                    if target[-1] == "*":
                        module.glob_reexports.append(target[:-1])
                    else:
                        module.reexports[alias or target[-1]] = target
        for name in _MOD_DECL.findall(module.code):
            for candidate, grandchildren in ((child_dir / f"{name}.rs", child_dir / name), (child_dir / name / "mod.rs", child_dir / name)):
                if candidate.is_file():
                    self._load(path + (name,), candidate, grandchildren)
                    module.children[name] = self.modules[path + (name,)]
                    break

    def _start(self, module: RustModule, first: str, inline_depth: int) -> tuple[RustModule | None, int]:
        """The module a path's first segment names, and how many segments that consumed."""
        if first == "crate":
            return self.modules[()], 1
        if first == "self":
            return module, 1
        if first == "super":
            return module, 0          # resolved segment by segment in resolve()
        if first in module.children:
            return module, 0
        return None, 0                # another crate

    def resolve(self, module: RustModule, segments: list[str], inline_depth: int = 0, seen=None) -> RustModule | None:
        """The module file that defines what `segments` (a path written in `module`) names."""
        seen = set() if seen is None else seen
        current, used = self._start(module, segments[0], inline_depth)
        if current is None:
            return None
        rest = segments[used:]
        # `super` first leaves the inline modules the path is written in, then goes up the files.
        while rest and rest[0] == "super":
            if inline_depth > 0:
                inline_depth -= 1
            elif current.path:
                current = self.modules[current.path[:-1]]
            rest = rest[1:]
        while rest and rest[0] in current.children:
            current = current.children[rest[0]]
            rest = rest[1:]
        if not rest or rest[0] == "*":
            return current
        name = rest[0]
        key = (current.path, name)
        if name not in current.items and key not in seen:
            seen.add(key)
            if name in current.reexports:
                target = self.resolve(current, current.reexports[name], 0, seen)
                if target is not None:
                    return target
            for glob in current.glob_reexports:
                target = self.resolve(current, glob + [name], 0, seen)
                if target is not None and name in target.items:
                    return target
        return current

    def inline_depths(self, code: str) -> list[int]:
        """Per character: how many inline `mod x { ... }` blocks enclose it."""
        depth_at = [0] * len(code)
        stack, braces = [], 0
        opening = {m.end() - 1 for m in re.finditer(r"\bmod\s+[A-Za-z_][A-Za-z0-9_]*\s*\{", code)}
        for k, ch in enumerate(code):
            if ch == "{":
                braces += 1
                if k in opening:
                    stack.append(braces)
            elif ch == "}":
                if stack and stack[-1] == braces:
                    stack.pop()
                braces -= 1
            depth_at[k] = len(stack)
        return depth_at

    def edges(self) -> dict[str, set[str]]:
        graph: dict[str, set[str]] = {}
        for module in self.modules.values():
            name = self.name(module)
            out = graph.setdefault(name, set())
            depth = self.inline_depths(module.code)
            targets: list[tuple[list[str], int]] = []
            for m in _USE.finditer(module.code):
                if m.group(1):
                    continue                       # a re-export: followed, not a dependency
                targets += [(t, depth[m.start()]) for t, _ in expand_use_tree(m.group(2))]
            uses = [(m.start(), m.end()) for m in _USE.finditer(module.code)]
            qualified = [_QUALIFIED]
            if module.children:
                qualified.append(re.compile(r"(?<![A-Za-z0-9_:])((?:" + "|".join(sorted(module.children))
                                            + r")(?:::[A-Za-z_][A-Za-z0-9_]*)+)"))
            for pattern in qualified:
                for m in pattern.finditer(module.code):
                    if not any(a <= m.start() < b for a, b in uses):
                        targets.append((m.group(1).split("::"), depth[m.start()]))
            for segments, inline in targets:
                target = self.resolve(module, segments, inline)
                if target is not None and target is not module:
                    out.add(self.name(target))
        return graph


def rust_crate_roots(src: Path) -> list[Path]:
    roots = [src / name for name in ("lib.rs", "main.rs") if (src / name).is_file()]
    bin_dir = src / "bin"
    if bin_dir.is_dir():
        roots += sorted(bin_dir.glob("*.rs")) + sorted(p for p in bin_dir.glob("*/main.rs"))
    return roots


def rust_graph(src: Path, base: Path) -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for root in rust_crate_roots(src):
        for name, targets in RustCrate(root, base).edges().items():
            graph.setdefault(name, set()).update(targets)
    return graph

# ---- Python ----------------------------------------------------------------------------------------


def python_modules(package: Path) -> dict[str, Path]:
    """Dotted module name (from the package's own name) -> file."""
    out = {}
    for file in sorted(package.rglob("*.py")):
        parts = list(file.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = file
    return out


def python_graph(package: Path, base: Path) -> dict[str, set[str]]:
    modules = python_modules(package)
    graph: dict[str, set[str]] = {}
    for name, file in modules.items():
        is_package = file.name == "__init__.py"
        here = name.split(".") if is_package else name.split(".")[:-1]
        out = graph.setdefault(str(file.relative_to(base)), set())
        for node in ast.walk(ast.parse(file.read_text(encoding="utf-8"), str(file))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    anchor = here[:len(here) - (node.level - 1)] if node.level > 1 else here
                    source = ".".join(anchor + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                for alias in node.names:
                    sub = f"{source}.{alias.name}"
                    targets.append(sub if sub in modules else source)
            for target in targets:
                # `import a.b.c` of a package module: the deepest module of that name.
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target and target != name:
                    out.add(str(modules[target].relative_to(base)))
    return graph

# ---- cycles ----------------------------------------------------------------------------------------


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm (iterative): the components with more than one module."""
    index, low, on_stack, stack, order, out = {}, {}, set(), [], [0], []
    nodes = sorted(set(graph) | {t for ts in graph.values() for t in ts})

    for start in nodes:
        if start in index:
            continue
        work = [(start, iter(sorted(graph.get(start, ()))))]
        index[start] = low[start] = order[0]
        order[0] += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            advanced = False
            for child in children:
                if child not in index:
                    index[child] = low[child] = order[0]
                    order[0] += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                    advanced = True
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    out.append(sorted(component))
    return out


def one_cycle(graph: dict[str, set[str]], component: list[str]) -> list[str]:
    """A shortest cycle through the component's first module (breadth-first within the component)."""
    members, start = set(component), component[0]
    parent, frontier = {start: None}, [start]
    while frontier:
        following = []
        for node in frontier:
            for child in sorted(graph.get(node, ())):
                if child == start:
                    path = [node]
                    while parent[path[-1]] is not None:
                        path.append(parent[path[-1]])
                    return [start] + path[::-1][1:] + [start] if len(path) > 1 else [start, node, start]
                if child in members and child not in parent:
                    parent[child] = node
                    following.append(child)
        frontier = following
    return component + [component[0]]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rust", action="append", metavar="SRC_DIR",
                    help="a crate's src directory (repeatable; default: " + ", ".join(DEFAULT_RUST) + ")")
    ap.add_argument("--python", action="append", metavar="PACKAGE_DIR",
                    help="a Python package directory (repeatable; default: " + ", ".join(DEFAULT_PYTHON) + ")")
    args = ap.parse_args(argv)
    explicit = args.rust is not None or args.python is not None
    rust = [Path(p) for p in (args.rust or ([] if explicit else [REPO_ROOT / p for p in DEFAULT_RUST]))]
    python = [Path(p) for p in (args.python or ([] if explicit else [REPO_ROOT / p for p in DEFAULT_PYTHON]))]
    found = 0
    for kind, trees, build in (("rust", rust, rust_graph), ("python", python, python_graph)):
        for tree in trees:
            if not tree.is_dir():
                print(f"check_import_cycles: no directory {tree}", file=sys.stderr)
                return 2
            tree = tree.resolve()
            base = REPO_ROOT if tree.is_relative_to(REPO_ROOT) else tree.parent
            graph = build(tree, base)
            components = strongly_connected(graph)
            for component in components:
                print(f"import cycle ({kind}): " + " -> ".join(one_cycle(graph, component)))
                if len(component) > 2:
                    print(f"  the modules that import each other, directly or not: {', '.join(component)}")
            found += len(components)
            if not components:
                print(f"check_import_cycles: {tree}: {len(graph)} modules, no cycle")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
