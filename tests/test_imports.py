"""Every module of the package imports on its own in a fresh interpreter.

The test suite imports modules in one order; an import cycle that only breaks when another module comes first (the
command line imports just what it needs) would pass every other test. One interpreter per module, a few at a time.
"""

import pkgutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import mitlplan


def _modules() -> list[str]:
    return sorted(m.name for m in pkgutil.walk_packages(mitlplan.__path__, prefix="mitlplan.")
                  if not m.name.endswith("__main__"))  # fmt: skip


def test_every_module_imports_first_in_a_fresh_interpreter():
    modules = _modules()
    assert len(modules) > 40 and "mitlplan.automata.export" in modules and "mitlplan.team.repair" in modules

    def load(name: str) -> tuple[str, int, str]:
        done = subprocess.run([sys.executable, "-c", f"import {name}"], capture_output=True, text=True, timeout=120)
        return name, done.returncode, done.stderr.strip().splitlines()[-1:] if done.returncode else ""

    with ThreadPoolExecutor(max_workers=4) as pool:
        failed = [(name, err) for name, rc, err in pool.map(load, modules) if rc != 0]
    assert not failed, failed


def test_the_names_moved_to_the_explicit_product_module_are_still_importable_from_the_product_module():
    code = ("from mitlplan.automata.product import ExplicitProduct, explore_product, product_to_dot\n"
            "from mitlplan.automata import explicit\n"
            "assert product_to_dot is explicit.product_to_dot and ExplicitProduct is explicit.ExplicitProduct\n"
            "import mitlplan.automata.product as p\n"
            "try:\n    p.no_such_name\nexcept AttributeError as e:\n    print(e)\n")  # fmt: skip
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "has no attribute 'no_such_name'" in done.stdout
