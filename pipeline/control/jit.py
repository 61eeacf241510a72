"""CasADi Functions compiled to C: one generated file per group, the groups compiled at once, loaded back."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import casadi as ca


def compile_functions(groups: list[list[ca.Function]], directory: str, flags: list[str]) -> list[list[ca.Function]]:
    """Each group of functions (with every function they call) generated into ``directory``/group<i>.c, all
    compiled at the same time (one C compiler process per group: ``$CC``, else ``cc``, with ``flags``) and loaded as
    externals of the same names. A compiled function named ``jac_<name>`` in the same group is CasADi's Jacobian of
    ``<name>``. RuntimeError naming the compiler's complaint when it is missing or fails."""
    out, compiler = Path(directory), os.environ.get("CC", "cc")
    libraries, running = [], []
    for i, group in enumerate(groups):
        gen = ca.CodeGenerator(f"group{i}.c", {"with_header": False})
        for f in group:
            gen.add(f)
        gen.generate(str(out) + os.sep)
        libraries.append(out / f"group{i}.so")
        cmd = [compiler, "-fPIC", "-shared", *flags, str(out / f"group{i}.c"), "-o", str(libraries[-1])]
        try:
            running.append(subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True))
        except OSError as exc:
            raise RuntimeError(f"{compiler}: {exc}") from None
    errors = [proc.communicate()[1] for proc in running]
    for proc, err in zip(running, errors, strict=True):
        if proc.returncode != 0:
            raise RuntimeError(f"{compiler} exited {proc.returncode}: {err.strip()[-300:]}")
    return [[ca.external(f.name(), str(lib)) for f in group] for group, lib in zip(groups, libraries, strict=True)]
