"""gltf_buffer: one binary buffer for a pygltflib document, built view by view.

Every bufferView starts on a 4-byte boundary (glTF asks for the component size;
4 covers every type we write, and matrices never occur), the data is
little-endian, and nothing depends on anything but the arrays given, so the
same arrays give the same bytes.
"""
from typing import Optional

import numpy as np
import pygltflib
from numpy.typing import ArrayLike

COMPONENT = {
    np.dtype(np.float32): pygltflib.FLOAT,
    np.dtype(np.uint32): pygltflib.UNSIGNED_INT,
    np.dtype(np.uint16): pygltflib.UNSIGNED_SHORT,
    np.dtype(np.uint8): pygltflib.UNSIGNED_BYTE,
    np.dtype(np.int16): pygltflib.SHORT,
    np.dtype(np.int8): pygltflib.BYTE,
}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


class BufferBuilder:
    """Appends accessors (and their bufferViews) to `gltf`; `blob()` is the buffer's bytes.

    Parameters
    ----------
    gltf : pygltflib.GLTF2
    """

    def __init__(self, gltf: pygltflib.GLTF2):
        self.gltf = gltf
        self.parts = []
        self.length = 0

    def view(self, data: bytes, target: Optional[int] = None) -> int:
        """A bufferView over raw bytes, padded to 4 bytes; returns its index."""
        pad = -self.length % 4
        if pad:
            self.parts.append(b"\0" * pad)
            self.length += pad
        self.gltf.bufferViews.append(pygltflib.BufferView(buffer=0, byteOffset=self.length, byteLength=len(data), target=target))
        self.parts.append(data)
        self.length += len(data)
        return len(self.gltf.bufferViews) - 1

    def accessor(self, array: ArrayLike, kind: str, target: Optional[int] = None, bounds: bool = False,
                 name: Optional[str] = None, normalized: bool = False) -> int:
        """An accessor over a new bufferView holding `array` (rows are elements).

        Parameters
        ----------
        array : array
            Shape (count,) for SCALAR or (count, width); its dtype picks the component type.
        kind : {"SCALAR", "VEC2", "VEC3", "VEC4"}
        target : int, optional
            ARRAY_BUFFER or ELEMENT_ARRAY_BUFFER for vertex data.
        bounds : bool
            Write min and max (required for POSITION and animation inputs).
        normalized : bool
            Integer components read as fractions (UNSIGNED_SHORT: value / 65535).
        """
        a = np.ascontiguousarray(array)
        width = WIDTH[kind]
        count = a.shape[0] if a.ndim else 1
        if a.size != count * width:
            raise ValueError(f"gltf_buffer: {kind} accessor got an array of shape {a.shape}")
        a = a.reshape(count, width)
        component = COMPONENT[a.dtype]
        index = self.view(a.astype(a.dtype.newbyteorder("<"), copy=False).tobytes(), target)
        acc = pygltflib.Accessor(bufferView=index, byteOffset=0, componentType=component, count=count, type=kind, name=name,
                                 normalized=True if normalized else None)
        if bounds:
            acc.min, acc.max = _bounds(a)
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def zeros(self, count: int, kind: str, bounds: bool = True, name: Optional[str] = None) -> int:
        """A float accessor of zeros without a bufferView (glTF 2.0 3.6.2.1: it reads as zeros)."""
        width = WIDTH[kind]
        acc = pygltflib.Accessor(byteOffset=None, componentType=pygltflib.FLOAT, count=count, type=kind, name=name)
        if bounds:
            acc.min, acc.max = [0.0] * width, [0.0] * width
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def blob(self) -> bytes:
        """The buffer's bytes: every view so far, padded to a multiple of 4."""
        pad = -self.length % 4
        return b"".join(self.parts) + b"\0" * pad


def unorm16(values: ArrayLike) -> np.ndarray:
    """Fractions in [0, 1] as normalized UNSIGNED_SHORT (round to nearest: error <= 1/131070)."""
    return np.round(np.clip(np.asarray(values, dtype=float), 0.0, 1.0) * 65535.0).astype(np.uint16)


def _bounds(a):
    if a.dtype.kind == "f":
        return [float(x) for x in a.min(axis=0)], [float(x) for x in a.max(axis=0)]
    return [int(x) for x in a.min(axis=0)], [int(x) for x in a.max(axis=0)]
