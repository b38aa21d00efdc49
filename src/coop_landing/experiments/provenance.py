"""What produced a result: a digest of the library's source, so that a results file is
resumed only by the same code, and a cluster runs only workers with the same code as the
client (a worker on another checkout would give other rows for the same trial)."""
from __future__ import annotations

import functools
import hashlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1]        # src/coop_landing


@functools.lru_cache(maxsize=1)
def code_digest() -> str:
    """sha256 over every .py file of the package (path and content), first 16 hex digits."""
    h = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        if any(part.startswith(".") for part in path.relative_to(PACKAGE).parts) or \
                not path.is_file():        # editor lock files, dangling links
            continue
        h.update(str(path.relative_to(PACKAGE)).encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]
