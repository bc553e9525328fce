"""The one reader of user files: measured clusters (CSV or extxyz) and target probabilities.

CSV cluster: one row 'species,x,y' per bubble (species S or L; a header row and
'#' comments are allowed).  extxyz: frames as `clusters export --format extxyz`
writes them (or any extxyz whose Properties name a per-atom `bubble` column of
S/L, else whose species column is S or L).  Target: rows 'index,probability'.
Coordinates are multiplied by `scale` to reach sigma_LL.  Every problem is an
InputError naming the file and line.
"""
from __future__ import annotations

import math
import os
import re

import numpy as np

from landscape.errors import InputError


# a measured cluster holds a few bubbles; a bigger file is refused before it is read
MAX_FILE_BYTES = 64 * 2**20
MAX_FILE_BUBBLES = 1000


def _lines(path: str) -> list[str]:
    try:
        size = os.path.getsize(path)
        if size > MAX_FILE_BYTES:
            raise InputError(f"{path} is {size / 2**20:.0f} MiB; a coordinate or target file may hold "
                             f"at most {MAX_FILE_BYTES // 2**20} MiB")
        # utf-8-sig: spreadsheet programs start a CSV with a byte-order mark
        with open(path, encoding="utf-8-sig") as f:
            return f.read().splitlines()
    except UnicodeDecodeError as exc:
        raise InputError(f"{path} is not a UTF-8 text file (byte {exc.start}: {exc.reason})") from None
    except IsADirectoryError:
        raise InputError(f"{path} is a directory, not a file") from None
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror}") from None


def csv_rows(path: str):
    """(line number, stripped fields) of every non-blank, non-comment row."""
    for number, line in enumerate(_lines(path), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        yield number, [p.strip() for p in line.strip().split(",")]


def _floats(path: str, number: int, values) -> list[float] | None:
    """The numbers of a row, None if one is not a number; InputError if one is NaN or infinite."""
    try:
        out = [float(v) for v in values]
    except ValueError:
        return None
    if not all(math.isfinite(v) for v in out):
        raise InputError(f"{path}:{number}: coordinates must be finite numbers")
    return out


def check_scale(scale: float) -> float:
    """--scale, which must be a positive finite number."""
    if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale > 0):
        raise InputError(f"--scale must be a positive finite number, got {scale!r}")
    return float(scale)


def _species_code(path: str, number: int, text: str) -> int:
    if text.upper() not in ("S", "L"):
        raise InputError(f"{path}:{number}: species must be S or L, got {text!r}")
    return 0 if text.upper() == "S" else 1


def _frame(path: str, species: list, xy: list, scale: float):
    if len(species) < 2:
        raise InputError(f"{path} holds fewer than two bubbles")
    if len(species) > MAX_FILE_BUBBLES:
        raise InputError(f"{path} holds {len(species)} bubbles; a cluster file may hold at most {MAX_FILE_BUBBLES}")
    positions = np.array(xy, dtype=float) * scale
    i, j, r2 = closest_pair(positions)
    if r2 == 0.0:
        x, y = xy[i]
        raise InputError(f"{path}: bubbles {i + 1} and {j + 1} sit at one point ({x:g}, {y:g}); "
                         f"the energy of a pair is undefined there")
    return positions, np.array(species, dtype=np.int64)


def closest_pair(positions: np.ndarray) -> tuple[int, int, float]:
    """(i, j, r^2) of the closest two bubbles of positions (N, 2), N >= 2, i < j, with r^2 as the
    energy kernels compute it: 0 for one point, and for two closer than 1e-154 (the square
    underflows), where a pair's energy is undefined."""
    d = positions[:, None, :] - positions[None, :, :]
    r2 = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1]
    r2[np.tril_indices(len(positions))] = np.inf
    i, j = np.unravel_index(np.argmin(r2), r2.shape)
    return int(i), int(j), float(r2[i, j])


def _read_csv(path: str, scale: float):
    species, xy = [], []
    for row, (number, parts) in enumerate(csv_rows(path)):
        if len(parts) != 3:
            raise InputError(f"{path}:{number}: expected 'species,x,y', got {','.join(parts)!r}")
        xy_row = _floats(path, number, parts[1:])
        if xy_row is None:
            if row == 0:
                continue  # the header: only the first row may be one
            raise InputError(f"{path}:{number}: coordinates must be numbers, got {parts[1]!r}, {parts[2]!r}")
        x, y = xy_row
        species.append(_species_code(path, number, parts[0]))
        xy.append((x, y))
        if len(species) > MAX_FILE_BUBBLES:
            break   # _frame refuses it
    return [_frame(path, species, xy, scale)]


_PROPERTIES = re.compile(r"Properties=(\S+)", re.IGNORECASE)


def _properties(path: str, number: int, text: str) -> list[tuple[str, int]]:
    """The columns named by an extxyz Properties value NAME:TYPE:WIDTH:...: [(name, width), ...]."""
    fields = text.split(":")
    try:
        if len(fields) % 3:
            raise ValueError
        columns = [(fields[i].lower(), int(fields[i + 2])) for i in range(0, len(fields), 3)]
    except ValueError:
        raise InputError(f"{path}:{number}: malformed Properties={text!r} (expected NAME:TYPE:WIDTH:..., "
                         f"e.g. species:S:1:pos:R:3)") from None
    if any(width < 1 for _, width in columns):
        raise InputError(f"{path}:{number}: Properties={text!r} gives a column a width below 1")
    return columns


def _read_extxyz(path: str, scale: float):
    lines, frames, k = _lines(path), [], 0
    while k < len(lines):
        if not lines[k].strip():
            k += 1
            continue
        try:
            count = int(lines[k].strip())
        except ValueError:
            raise InputError(f"{path}:{k + 1}: expected the number of bubbles of a frame") from None
        if count > MAX_FILE_BUBBLES:
            raise InputError(f"{path}:{k + 1}: a frame of {count} bubbles; a cluster may hold at most "
                             f"{MAX_FILE_BUBBLES}")
        if count < 2 or k + 2 + count > len(lines):
            raise InputError(f"{path}:{k + 1}: frame of {count} bubbles is incomplete or too small")
        columns = [("species", 1), ("pos", 3)]
        match = _PROPERTIES.search(lines[k + 1])
        if match:
            columns = _properties(path, k + 2, match.group(1))
        offsets, at = {}, 0
        for name, width in columns:
            offsets[name] = (at, width)
            at += width
        if "pos" not in offsets or offsets["pos"][1] < 2:
            raise InputError(f"{path}:{k + 2}: the Properties of the frame name no 'pos' column of "
                             f"at least 2 values")
        kind = "bubble" if "bubble" in offsets else "species"
        species, xy = [], []
        for number in range(k + 3, k + 3 + count):
            parts = lines[number - 1].split()
            if len(parts) < at:
                raise InputError(f"{path}:{number}: expected {at} columns, got {len(parts)}")
            p0 = offsets["pos"][0]
            xy_row = _floats(path, number, parts[p0:p0 + 2])
            if xy_row is None:
                raise InputError(f"{path}:{number}: coordinates must be numbers")
            x, y = xy_row
            species.append(_species_code(path, number, parts[offsets[kind][0]]))
            xy.append((x, y))
        frames.append(_frame(path, species, xy, scale))
        k += 2 + count
    if not frames:
        raise InputError(f"{path} holds no frame")
    return frames


def read_frames(path: str, scale: float = 1.0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Every cluster in a CSV (one) or extxyz (one per frame) file:
    [(positions (N, 2) * scale, species (N,)), ...]."""
    scale = check_scale(scale)
    if path.lower().endswith((".xyz", ".extxyz")):
        return _read_extxyz(path, scale)
    return _read_csv(path, scale)


def read_coordinates(path: str, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """One measured cluster: (positions (N, 2) * scale, species (N,))."""
    frames = read_frames(path, scale)
    if len(frames) != 1:
        raise InputError(f"{path} holds {len(frames)} clusters; give a file with one")
    return frames[0]


def read_target(path: str, n_clusters: int) -> np.ndarray:
    """Target probabilities from rows 'index,probability' (index 1..n_clusters, each at most
    once, probabilities finite and >= 0, not all 0), normalised to sum 1: shape (n_clusters,)."""
    target = np.zeros(n_clusters)
    seen = set()
    for number, parts in csv_rows(path):
        try:
            index, p = int(parts[0]), float(parts[1])
        except (ValueError, IndexError, OverflowError):
            if not seen:
                continue  # header
            raise InputError(f"{path}:{number}: expected 'index,probability'") from None
        if not 1 <= index <= n_clusters:
            raise InputError(f"{path}:{number}: cluster index {index} outside 1..{n_clusters}")
        if index in seen:
            raise InputError(f"{path}:{number}: cluster index {index} given twice")
        if not (math.isfinite(p) and p >= 0):
            raise InputError(f"{path}:{number}: probability must be a finite number >= 0, got {parts[1]!r}")
        seen.add(index)
        target[index - 1] = p
    if target.sum() <= 0:
        raise InputError(f"{path} holds no positive probability")
    return target / target.sum()
