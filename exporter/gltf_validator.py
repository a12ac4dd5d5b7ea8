"""gltf_validator: the Khronos glTF-Validator (npm `gltf-validator`) run through Node.

Install once: ``npm ci --prefix tools/gltf-validator`` (the project's setup script does).
`validate_glb(path)` returns the validator's report (a dict: ``issues.numErrors``,
``issues.numWarnings``, ``issues.messages``, ...).

The script (tools/gltf-validator/validate.mjs) reads files as the player does:
only regular files, size-bounded, and external resources (every buffer or image
URI, used or not) only from the file's own folder; a refused one is an
``IO_ERROR`` message at its URI saying why. So a hostile file can make the
validator neither read outside its folder nor wait on a FIFO or a device.
"""
import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Union

# tools/gltf-validator in a source checkout (the package is installed editable).
TOOL_DIR = Path(__file__).resolve().parent.parent / "tools" / "gltf-validator"


class ValidatorUnavailable(RuntimeError):
    """Node or the npm package is missing; the message says how to install them."""


def validator_command() -> list[str]:
    """The command that runs the validator script, or raise `ValidatorUnavailable`."""
    node = shutil.which(os.environ.get("TOON25D_NODE", "node"))
    if node is None:
        raise ValidatorUnavailable("gltf_validator: node is not installed (Debian: apt-get install nodejs npm)")
    script = TOOL_DIR / "validate.mjs"
    package = TOOL_DIR / "node_modules" / "gltf-validator"
    if not script.is_file():
        raise ValidatorUnavailable(f"gltf_validator: {script} is missing (run from a toon25d source checkout)")
    if not package.is_dir():
        raise ValidatorUnavailable(f"gltf_validator: the npm package is not installed: run npm ci --prefix {TOOL_DIR}")
    return [node, str(script)]


def validate_glb(path: Union[str, os.PathLike], timeout: float = 120) -> dict:
    """The glTF-Validator's report on one file.

    Parameters
    ----------
    path : str or os.PathLike
    timeout : float
        Seconds.

    Returns
    -------
    report : dict

    Raises
    ------
    ValidatorUnavailable
        Node or the validator is not installed.
    RuntimeError
        The validator could not run on the file.
    """
    cmd = validator_command() + [os.path.abspath(os.fspath(path))]  # (a name starting with "-" is no option)
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"gltf_validator: timed out after {timeout:g} s on {path}") from None
    if done.returncode != 0:
        raise RuntimeError(f"gltf_validator: failed on {path}: {done.stderr.strip() or done.returncode}")
    return json.loads(done.stdout)


def summary(report: dict) -> tuple[int, int, int, int]:
    """``(errors, warnings, infos, hints)`` of a report."""
    issues = report.get("issues", {})
    return tuple(int(issues.get(k, 0)) for k in ("numErrors", "numWarnings", "numInfos", "numHints"))
