"""Type stubs of the native module; the documented API is the `vipgran` package."""

from typing import Any

__version__: str
DEFAULT_CONFIG: str

def load(path: str) -> dict[str, Any]: ...
def simulate(config: str, out: str, resume: bool = False, quiet: bool = True) -> dict[str, Any]: ...
def check_config(config: str) -> str: ...
