"""Reading signal files: every format the study reads, and every file that
cannot be a signal refused with where and what to change (nothing lost
silently: no sample taken for a header, no NaN passed on, no pickle)."""

from __future__ import annotations

import numpy as np
import pytest

import packfatigue as pf
from packfatigue.signals import read_signal


def _csv(tmp_path, text, name="s.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


# ------------------------------------------------------------------- CSV
def test_a_csv_without_a_header_line_is_refused_not_short_of_a_sample(tmp_path):
    # polars would take "0.0,1.5" for the column names: the first sample lost
    p = _csv(tmp_path, "# a comment\n0.0,1.5\n0.1,2.0\n0.2,-1.0\n")
    with pytest.raises(ValueError) as e:
        read_signal(p)
    msg = str(e.value)
    assert f"{p}:2:" in msg and "holds numbers, not column names" in msg
    assert "header line" in msg and "lost" in msg


def test_a_one_column_csv_without_header_is_refused(tmp_path):
    p = _csv(tmp_path, "1.0\n2.0\n-1.0\n")
    with pytest.raises(ValueError, match="holds numbers, not column names"):
        read_signal(p)


def test_a_header_line_of_names_keeps_every_sample(tmp_path):
    p = _csv(tmp_path, "time_s,a\n0.0,1.5\n0.1,2.0\n0.2,-1.0\n")
    sig = read_signal(p)
    assert sig.data.tolist() == [[1.5, 2.0, -1.0]]  # three samples, typed above
    assert sig.dt_s == pytest.approx(0.1)


@pytest.mark.parametrize("sep, name", [(";", "semicolons"), ("\t", "tabs")])
def test_a_csv_not_separated_by_commas_says_to_use_commas(tmp_path, sep, name):
    p = _csv(tmp_path, f"time_s{sep}a\n0{sep}1,5\n0,1{sep}2\n")
    with pytest.raises(ValueError) as e:
        read_signal(p)
    msg = str(e.value)
    assert f"{p}:1: the columns are separated by {name}" in msg
    assert "comma-separated" in msg
    assert "truncate_ragged_lines" not in msg and "Schema" not in msg  # not polars' hints


@pytest.mark.parametrize("cell, shown", [
    ("x", "'x'"), ("nan", "'nan'"), ("NaN", "nan"), ("inf", "inf"), ("-inf", "-inf"),
    ("", "an empty cell"),
])
def test_a_bad_cell_names_its_line_column_and_value(tmp_path, cell, shown):
    # line 1 comment, line 2 header, samples 0.. on lines 3..; the bad one is sample 2, line 5
    p = _csv(tmp_path, f"# measured\ntime_s,a,b\n0.0,1,2\n0.1,2,3\n0.2,3,{cell}\n0.3,4,5\n")
    with pytest.raises(ValueError) as e:
        read_signal(p)
    msg = str(e.value)
    assert f"{p}:5: column 'b', sample 2: {shown} is not a finite number" in msg, msg
    assert "pick other columns" in msg


def test_a_text_cell_beyond_the_rows_polars_looks_at(tmp_path):
    rows = "".join(f"{k * 0.001},{k % 7}\n" for k in range(12_000))
    p = _csv(tmp_path, "time_s,a\n" + rows + "12.0,oops\n")
    with pytest.raises(ValueError) as e:
        read_signal(p)
    assert f"{p}:12002: column 'a', sample 12000: 'oops'" in str(e.value)
    assert "infer_schema_length" not in str(e.value)


def test_a_row_with_more_cells_than_the_header(tmp_path):
    p = _csv(tmp_path, "time_s,a\n0,1\n0.1,2,5\n0.2,3\n")
    with pytest.raises(ValueError) as e:
        read_signal(p)
    assert f"{p}:3: 3 cells where the header line has 2" in str(e.value)


@pytest.mark.parametrize("times, line, what", [
    ("0.0 0.1 0.1 0.3", 5, "0.1 s after 0.1 s on line 4"),   # repeated
    ("0.0 0.2 0.1 0.3", 5, "0.1 s after 0.2 s on line 4"),   # backwards
])
def test_a_time_column_that_does_not_increase_is_refused(tmp_path, times, line, what):
    rows = "".join(f"{t},{k}\n" for k, t in enumerate(times.split()))
    p = _csv(tmp_path, "# c\ntime_s,a\n" + rows)
    with pytest.raises(ValueError) as e:
        read_signal(p)
    msg = str(e.value)
    assert f"{p}:{line}: the time column 'time_s' is not strictly increasing: {what}" in msg, msg
    assert "sort the rows" in msg


def test_a_directory_is_not_a_signal(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        read_signal(tmp_path)


# ------------------------------------------------------------------- NPY
def test_an_empty_npy_file(tmp_path):
    p = tmp_path / "e.npy"
    p.write_bytes(b"")
    with pytest.raises(ValueError, match=r"is empty \(0 bytes\)"):
        read_signal(p)


def test_random_bytes_are_not_a_npy_and_never_unpickled(tmp_path):
    p = tmp_path / "r.npy"
    p.write_bytes(np.random.default_rng(2).bytes(500))
    with pytest.raises(ValueError) as e:
        read_signal(p)
    assert "is not a NumPy .npy file" in str(e.value)
    assert "allow_pickle" not in str(e.value)


def test_a_pickled_npy_is_refused_without_advice_to_unpickle(tmp_path):
    p = tmp_path / "o.npy"
    np.save(p, np.array([{"a": 1}, None], dtype=object), allow_pickle=True)
    with pytest.raises(ValueError) as e:
        read_signal(p)
    assert "never unpickles" in str(e.value) and "allow_pickle" not in str(e.value)


def test_a_truncated_npy(tmp_path):
    p = tmp_path / "t.npy"
    np.save(p, np.arange(1000.0))
    p.write_bytes(p.read_bytes()[:500])
    with pytest.raises(ValueError, match="truncated"):
        read_signal(p)


def test_an_npy_without_samples(tmp_path):
    p = tmp_path / "z.npy"
    np.save(p, np.zeros((2, 0)))
    with pytest.raises(ValueError, match="no samples"):
        read_signal(p)


# ------------------------------------------------------------- MAT, UFF
def test_mat_one_channel_per_column(tmp_path):
    import scipy.io

    x = np.arange(30.0).reshape(10, 3)  # 10 samples of 3 channels, MATLAB's way
    scipy.io.savemat(tmp_path / "m.mat", {"acc": x})
    sig = read_signal(tmp_path / "m.mat")
    assert sig.data.shape == (3, 10) and sig.data[1].tolist() == x[:, 1].tolist()
    scipy.io.savemat(tmp_path / "two.mat", {"acc": x, "t": np.arange(10.0)})
    with pytest.raises(ValueError, match="name the one to read"):
        read_signal(tmp_path / "two.mat")
    assert read_signal(tmp_path / "two.mat", variable="t").data.shape == (1, 10)


def test_mat_with_nan_names_the_channel_and_sample(tmp_path):
    import scipy.io

    x = np.ones((20, 2))
    x[7, 1] = np.nan
    scipy.io.savemat(tmp_path / "m.mat", {"acc": x})
    with pytest.raises(ValueError, match=r"channel 1 \(acc\[1\]\) holds nan at sample 7"):
        read_signal(tmp_path / "m.mat")


def test_uff_type_58(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    dt, n = 0.002, 50
    data = np.sin(np.arange(n) * 0.3)
    s = pyuff.prepare_58(
        binary=0, id1="acc1", id2="", id3="", id4="", id5="", func_type=1, ver_num=0,
        load_case_id=0, rsp_ent_name="pt", rsp_node=1, rsp_dir=3, ref_ent_name="pt",
        ref_node=0, ref_dir=0, ord_data_type=4, num_pts=n, abscissa_spacing=1,
        abscissa_min=0.0, abscissa_inc=dt, z_axis_value=0.0, abscissa_spec_data_type=17,
        abscissa_len_unit_exp=0, abscissa_force_unit_exp=0, abscissa_temp_unit_exp=0,
        abscissa_axis_units_lab="s", ordinate_spec_data_type=12, ordinate_len_unit_exp=0,
        ordinate_force_unit_exp=0, ordinate_temp_unit_exp=0, ordinate_axis_units_lab="g",
        orddenom_spec_data_type=0, orddenom_len_unit_exp=0, orddenom_force_unit_exp=0,
        orddenom_temp_unit_exp=0, orddenom_axis_units_lab="", z_axis_spec_data_type=0,
        z_axis_len_unit_exp=0, z_axis_force_unit_exp=0, z_axis_temp_unit_exp=0,
        z_axis_axis_units_lab="", data=data, x=np.arange(n) * dt)
    pyuff.UFF(str(tmp_path / "a.uff")).write_sets([s], mode="overwrite")
    sig = read_signal(tmp_path / "a.uff")
    assert sig.names == ["acc1"] and sig.data.shape == (1, n)
    assert sig.dt_s == pytest.approx(dt)
    assert np.allclose(sig.data[0], data, atol=1e-6)  # written as text


def test_unknown_suffix_lists_the_formats(tmp_path):
    p = _csv(tmp_path, "a\n1\n", name="s.xlsx")
    with pytest.raises(ValueError, match=r"\.csv, \.txt, \.npy, \.mat, \.uff, \.unv"):
        pf.read_signal(p)
