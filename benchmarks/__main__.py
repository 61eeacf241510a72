"""Run every benchmark: ``python -m benchmarks`` (or one: ``python -m benchmarks.bench_<area>``)."""
import importlib
import pkgutil
import sys

import benchmarks

failed = []
for info in sorted(pkgutil.iter_modules(benchmarks.__path__), key=lambda m: m.name):
    if info.name.startswith("bench_"):
        print(f"\n=== {info.name} ===", flush=True)
        module = importlib.import_module(f"benchmarks.{info.name}")
        if hasattr(module, "main") and module.main() is False:
            failed.append(info.name)
sys.exit(1 if failed else 0)
