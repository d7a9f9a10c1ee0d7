"""A mesh sequence as one glTF 2.0 binary: frames as morph targets, played by
an animation.

The first frame is the base mesh; frame i > 0 is morph target i - 1 (its
offsets from the base). The animation's keyframe i gives target i - 1 weight
1 and all others 0, and glTF interpolates the weights linearly between
keyframes, so playing it moves every vertex along the straight segment
between consecutive frames: the sequence itself at its frames. Vertex normals
are morphed alongside the positions, for smooth shading.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pygltflib as gl

from ..errors import PartmorphError
from ..geometry import vertex_normals
from .artifacts import atomic_path


class _Buffer:
    """Accumulates the binary chunk and its views and accessors."""

    def __init__(self, gltf: gl.GLTF2) -> None:
        self.gltf, self.chunks, self.size = gltf, [], 0

    def add(self, array: np.ndarray, kind: str, component: int, target=None) -> int:
        data = np.ascontiguousarray(array).tobytes()
        self.gltf.bufferViews.append(
            gl.BufferView(
                buffer=0, byteOffset=self.size, byteLength=len(data), target=target
            )
        )
        pad = (-len(data)) % 4
        self.chunks.append(data + b"\0" * pad)
        self.size += len(data) + pad
        accessor = gl.Accessor(
            bufferView=len(self.gltf.bufferViews) - 1,
            componentType=component,
            count=len(array),
            type=kind,
        )
        if kind == gl.VEC3 or kind == gl.SCALAR and component == gl.FLOAT:
            flat = array.reshape(len(array), -1)
            accessor.min = flat.min(axis=0).astype(float).tolist()
            accessor.max = flat.max(axis=0).astype(float).tolist()
        self.gltf.accessors.append(accessor)
        return len(self.gltf.accessors) - 1


def write_glb(
    path: str | os.PathLike,
    frames: np.ndarray,
    F: np.ndarray,
    duration: float = 2.0,
    name: str = "sequence",
) -> Path:
    """Write `frames` as one animated `.glb`.

    Parameters
    ----------
    path : output file (written atomically).
    frames : (T, n, 3) vertex positions, T >= 2.
    F : (f, 3) triangles.
    duration : seconds from the first frame to the last.
    name : the mesh's name.
    """
    frames = _checked_frames(frames)
    gltf = gl.GLTF2(asset=gl.Asset(generator="partmorph", version="2.0"))
    buffer = _Buffer(gltf)
    # The mesh's data first, then the animation's: the order of the binary.
    gltf.meshes.append(_morph_mesh(buffer, frames, F, name))
    gltf.materials.append(_material())
    gltf.nodes.append(gl.Node(mesh=0, name=name))
    gltf.scenes.append(gl.Scene(nodes=[0]))
    gltf.scene = 0
    gltf.animations.append(_frame_animation(buffer, len(frames), duration))
    gltf.buffers.append(gl.Buffer(byteLength=buffer.size))
    gltf.set_binary_blob(b"".join(buffer.chunks))
    with atomic_path(path) as tmp:
        gltf.save_binary(str(tmp))
    return Path(path)


def _checked_frames(frames: np.ndarray) -> np.ndarray:
    """(T, n, 3) float64 `frames`, refused unless T >= 2 and all finite."""
    frames = np.asarray(frames, dtype=np.float64)
    if frames.ndim != 3 or frames.shape[2] != 3 or len(frames) < 2:
        raise PartmorphError(f"need (T >= 2, n, 3) frames, got {frames.shape}")
    if not np.isfinite(frames).all():
        raise PartmorphError("frames have non-finite coordinates")
    return frames


def _morph_mesh(
    buffer: _Buffer, frames: np.ndarray, F: np.ndarray, name: str
) -> gl.Mesh:
    """The mesh: frame 0 as the base, frame i > 0 as morph target i - 1.

    Parameters
    ----------
    buffer : where the triangles, the base's positions and normals, and each
        target's offsets from them go.
    frames : (T, n, 3) vertex positions.
    F : (f, 3) triangles.
    name : the mesh's name.
    """
    T = len(frames)
    base = frames[0].astype(np.float32)
    normals = [vertex_normals(V, F).astype(np.float32) for V in frames]
    indices = buffer.add(
        np.asarray(F, dtype=np.uint32).reshape(-1),
        gl.SCALAR,
        gl.UNSIGNED_INT,
        gl.ELEMENT_ARRAY_BUFFER,
    )
    position = buffer.add(base, gl.VEC3, gl.FLOAT, gl.ARRAY_BUFFER)
    normal = buffer.add(normals[0], gl.VEC3, gl.FLOAT, gl.ARRAY_BUFFER)
    targets = [
        {
            "POSITION": buffer.add(
                frames[i].astype(np.float32) - base, gl.VEC3, gl.FLOAT, gl.ARRAY_BUFFER
            ),
            "NORMAL": buffer.add(
                normals[i] - normals[0], gl.VEC3, gl.FLOAT, gl.ARRAY_BUFFER
            ),
        }
        for i in range(1, T)
    ]
    return gl.Mesh(
        name=name,
        primitives=[
            gl.Primitive(
                attributes=gl.Attributes(POSITION=position, NORMAL=normal),
                indices=indices,
                targets=[gl.Attributes(**t) for t in targets],
                material=0,
            )
        ],
        weights=[0.0] * (T - 1),
        extras={"targetNames": [f"frame_{i:03d}" for i in range(1, T)]},
    )


def _material() -> gl.Material:
    """The mesh's one material: a matte clay colour, both sides shaded."""
    return gl.Material(
        pbrMetallicRoughness=gl.PbrMetallicRoughness(
            baseColorFactor=[0.8, 0.7, 0.6, 1.0], metallicFactor=0.0
        ),
        doubleSided=True,
    )


def _frame_animation(buffer: _Buffer, T: int, duration: float) -> gl.Animation:
    """The animation that plays the T frames over `duration` seconds: at
    keyframe i target i - 1 has weight 1 and every other target 0.

    Parameters
    ----------
    buffer : where the keyframe times and weights go.
    T : number of frames.
    duration : seconds from the first frame to the last.
    """
    times = buffer.add(
        np.linspace(0.0, duration, T, dtype=np.float32), gl.SCALAR, gl.FLOAT
    )
    weights = np.zeros((T, T - 1), dtype=np.float32)
    weights[np.arange(1, T), np.arange(T - 1)] = 1.0
    outputs = buffer.add(weights.reshape(-1), gl.SCALAR, gl.FLOAT)
    return gl.Animation(
        name="interpolation",
        samplers=[
            gl.AnimationSampler(input=times, output=outputs, interpolation="LINEAR")
        ],
        channels=[
            gl.AnimationChannel(
                sampler=0, target=gl.AnimationChannelTarget(node=0, path="weights")
            )
        ],
    )


def _accessor_array(gltf: gl.GLTF2, blob: bytes, index: int) -> np.ndarray:
    accessor = gltf.accessors[index]
    view = gltf.bufferViews[accessor.bufferView]
    dtype = {gl.FLOAT: np.float32, gl.UNSIGNED_INT: np.uint32}[accessor.componentType]
    width = {gl.SCALAR: 1, gl.VEC3: 3}[accessor.type]
    start = view.byteOffset + (accessor.byteOffset or 0)
    data = np.frombuffer(blob, dtype=dtype, count=accessor.count * width, offset=start)
    return data.reshape(accessor.count, width) if width > 1 else data


def read_glb(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a `.glb` written by `write_glb` back into frames.

    Returns
    -------
    frames : (T, n, 3) float32 positions, base plus each morph target.
    F : (f, 3) triangles.
    """
    gltf = gl.GLTF2().load_binary(str(path))
    blob = gltf.binary_blob()
    primitive = gltf.meshes[0].primitives[0]
    base = _accessor_array(gltf, blob, primitive.attributes.POSITION)
    # pygltflib reads targets back as plain dicts
    offsets = [
        _accessor_array(
            gltf, blob, t["POSITION"] if isinstance(t, dict) else t.POSITION
        )
        for t in primitive.targets
    ]
    F = _accessor_array(gltf, blob, primitive.indices).reshape(-1, 3).astype(np.int64)
    return np.stack([base, *(base + d for d in offsets)]), F
