"""The one reader of user files: valid files read back exactly, anything else is one InputError."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from landscape.storage.coordinates import read_coordinates, read_frames, read_target
from landscape.errors import InputError
from landscape.views.export import export


@settings(max_examples=200, deadline=None)
@given(content=st.binary(max_size=200) | st.text(alphabet="SL,.-+0123456789e\n #naif", max_size=120))
@pytest.mark.parametrize("suffix", [".csv", ".xyz"])
def test_any_bytes_read_or_refused_in_one_error(tmp_path_factory, content, suffix):
    path = tmp_path_factory.mktemp("c") / f"m{suffix}"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    try:
        frames = read_frames(str(path))
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    for positions, species in frames:
        assert np.all(np.isfinite(positions)) and set(species) <= {0, 1} and len(species) >= 2


def test_exported_extxyz_frames_read_back(catalog_12_6, tmp_path):
    path = tmp_path / "c.xyz"
    entry = catalog_12_6.entries[(3, 3)]
    export(catalog_12_6, [entry], "extxyz", str(path))
    frames = read_frames(str(path))
    assert len(frames) == len(entry.clusters)
    for (p, s), c in zip(frames, entry.clusters, strict=True):
        assert np.allclose(p, c.positions, atol=1e-12) and np.array_equal(s, c.species)
    with pytest.raises(InputError, match="holds 24 clusters"):
        read_coordinates(str(path))


def test_targets(tmp_path):
    good = tmp_path / "t.csv"
    good.write_text("index,probability\n1,1\n3,3\n")
    assert np.allclose(read_target(str(good), 3), [0.25, 0, 0.75])
    for body, message in [("1,0.5\n1,0.5\n", "twice"), ("1,nan\n", "finite"), ("1,-1\n", ">= 0"),
                          ("1,inf\n", "finite"), ("4,1\n", "outside"), ("1,0\n", "no positive")]:
        bad = tmp_path / "b.csv"
        bad.write_text(body)
        with pytest.raises(InputError, match=message):
            read_target(str(bad), 3)


@pytest.mark.parametrize("second", ["0,0", "1e-200,0"])
def test_two_bubbles_on_one_point_are_refused_by_name(tmp_path, second):
    # exactly one point, or so close that r^2 underflows: the pair energy has no value there
    path = tmp_path / "c.csv"
    path.write_text(f"species,x,y\nS,0,0\nL,1,0\nS,{second}\nL,0,1\n")
    with pytest.raises(InputError, match=r"bubbles 1 and 3 sit at one point \(0, 0\)"):
        read_frames(str(path))


def test_bubbles_close_but_apart_are_read(tmp_path):
    from landscape.storage.coordinates import closest_pair
    path = tmp_path / "c.csv"
    path.write_text("species,x,y\nS,0,0\nL,1,0\nS,1e-8,0\nL,0,1\n")
    (positions, species), = read_frames(str(path))
    assert positions[2, 0] == 1e-8 and list(species) == [0, 1, 0, 1]
    i, j, r2 = closest_pair(positions)
    assert (i, j) == (0, 2) and r2 == 1e-8 * 1e-8


def test_a_row_of_non_numbers_after_the_header_is_refused_by_line(tmp_path):
    # only the first row may be a header: a file of unreadable numbers says where, rather than
    # that it holds fewer than two bubbles
    path = tmp_path / "c.csv"
    path.write_text("species,x,y\nS,np.float64(0.5),0\nL,1,0\nS,0,1\n")
    with pytest.raises(InputError, match=r"c.csv:2: coordinates must be numbers"):
        read_coordinates(str(path))
