"""Every public function and method of the sources (fmu_src/) carries type annotations on its
parameters and its return: the FMU boundary and the library's API say their types."""
import ast
from pathlib import Path

SOURCES = Path(__file__).resolve().parents[1] / "fmu_src"


def _unannotated(path):
    """'file:line name: [what lacks an annotation]' for each public function of a module."""
    found = []

    def visit(node, public, in_class):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                visit(child, public and not child.name.startswith("_"), True)
            elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                if not public or (child.name.startswith("_") and child.name != "__init__"):
                    continue
                args = child.args
                params = args.posonlyargs + args.args + args.kwonlyargs
                if in_class and params and params[0].arg in ("self", "cls"):
                    params = params[1:]
                lacking = [p.arg for p in params if p.annotation is None]
                lacking += [f"*{a.arg}" for a in (args.vararg, args.kwarg) if a is not None and a.annotation is None]
                lacking += ["return"] if child.returns is None else []
                if lacking:
                    found.append(f"{path.relative_to(SOURCES)}:{child.lineno} {child.name}: {lacking}")

    visit(ast.parse(path.read_text()), True, False)
    return found


def test_every_public_function_is_annotated():
    missing = [m for path in sorted(SOURCES.rglob("*.py")) for m in _unannotated(path)]
    assert not missing, f"{len(missing)} public functions without complete annotations:\n" + "\n".join(missing)
