"""Results behave like Python objects: pandas takes a table as it is, column names that
`df.query` reads, a grid sweep as an xarray Dataset, columns listed by dir() (tab
completion), a package namespace without the modules it imports, useful reprs, and
progress reports of a sweep."""

import numpy as np
import pytest
from conftest import SCENARIOS, same_column

import vibrobot

FIG6 = SCENARIOS / "fig6_centrifugal_6hz_1s.toml"


@pytest.fixture(scope="module")
def table():
    return vibrobot.sweep(vibrobot.Scenario.load(FIG6), {"excitation.frequency_hz": [3.0, 6.0], "robot.m2": [0.05, 0.1]})


def test_pandas_takes_a_table_as_it_is(table):
    pd = pytest.importorskip("pandas")
    df = pd.DataFrame(table)
    assert df.shape == (4, len(table)) and list(df.columns) == list(table)
    for k in table:
        assert same_column(np.asarray(df[k]), table[k]) or df[k].tolist() == list(table[k]), k


def test_short_names_work_in_query(table):
    pytest.importorskip("pandas")
    df = table.to_pandas(names="short")
    assert list(df.columns)[:3] == ["point", "frequency_hz", "m2"]
    assert df.query("frequency_hz > 4 and m2 < 0.07")["point"].tolist() == [2]
    assert list(table.to_pandas().columns) == list(table)
    with pytest.raises(ValueError, match="names = 'dotted': must be 'full'"):
        table.to_pandas(names="dotted")
    # A name shared by two keys keeps its section.
    assert vibrobot.results.short_names(["point", "robot.m1", "ground.m1"]) == {
        "point": "point", "robot.m1": "robot_m1", "ground.m1": "ground_m1"}
    r = vibrobot.Scenario.load(FIG6).run()
    assert list(r.to_pandas(names="short").columns) == ["t", "x1", "v1", "a1"]


def test_a_grid_sweep_is_an_xarray_dataset_on_its_grid(table):
    xr = pytest.importorskip("xarray")
    ds = table.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert dict(ds.sizes) == {"excitation.frequency_hz": 2, "robot.m2": 2}
    assert ds["excitation.frequency_hz"].values.tolist() == [3.0, 6.0]
    assert ds["robot.m2"].values.tolist() == [0.05, 0.1]
    assert "point" not in ds and "periodicity" not in ds and "error" not in ds
    assert {"steady_mean_speed_m_s", "period_multiple", "converged", "rhs_evals"} <= set(ds.data_vars)
    assert ds["period_multiple"].dtype == np.int64 and ds["converged"].dtype == bool
    for i in range(table.rows):
        f, m2 = table["excitation.frequency_hz"][i], table["robot.m2"][i]
        cell = ds.sel({"excitation.frequency_hz": f, "robot.m2": m2})
        for k in ds.data_vars:
            assert same_column(np.atleast_1d(cell[k].values), table[k][i : i + 1]), k
    short = table.to_xarray(names="short")
    assert list(short.dims) == ["frequency_hz", "m2"]
    assert short.steady_mean_speed_m_s.sel(frequency_hz=6.0, m2=0.1) == ds["steady_mean_speed_m_s"][1, 1]
    with pytest.raises(ValueError, match="names = 'dotted': must be 'full'"):
        table.to_xarray(names="dotted")


def test_points_without_a_row_are_nan_on_the_grid():
    pytest.importorskip("xarray")
    s = vibrobot.Scenario.load(FIG6)
    vary = {"excitation.frequency_hz": [3.0, 4.0, 5.0], "robot.m2": [0.05, 0.1]}
    part = vibrobot.sweep(s, vary, points=[5, 0])
    ds = part.to_xarray()
    speed = ds["steady_mean_speed_m_s"].values
    assert speed.shape == (3, 2) and np.isnan(speed).sum() == 4
    assert speed[0, 0] == part["steady_mean_speed_m_s"][1] and speed[2, 1] == part["steady_mean_speed_m_s"][0]
    assert ds["period_multiple"].dtype == np.float64 and np.isnan(ds["period_multiple"].values[1, 0])


def test_to_xarray_without_xarray_says_how_to_install_it(table, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_xarray(name, *args, **kwargs):
        if name == "xarray":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_xarray)
    with pytest.raises(ImportError, match=r"^to_xarray\(\) needs xarray: pip install xarray$"):
        table.to_xarray()


def test_columns_are_in_dir_and_attributes(table):
    r = vibrobot.Scenario.load(FIG6).run()
    assert {"t", "x1", "v1", "a1", "summary", "to_pandas"} <= set(dir(r))
    assert {"steady_mean_speed_m_s", "point", "rows", "to_pandas"} <= set(dir(table))
    assert same_column(table.steady_mean_speed_m_s, table["steady_mean_speed_m_s"])
    st = vibrobot.steady(vibrobot.Scenario.load(FIG6))
    assert "periodicity" in dir(st) and st.periodicity == st["periodicity"]
    with pytest.raises(AttributeError, match="no column 'x3'"):
        table.x3


def test_the_package_lists_its_own_names():
    names = dir(vibrobot)
    assert {"Scenario", "sweep", "steady", "bifurcation", "RunResult", "distributed"} <= set(names)
    assert not {"np", "math", "Any", "Optional"} & set(names)


def test_reprs_say_what_a_result_holds(table):
    s = vibrobot.Scenario.load(FIG6)
    b = vibrobot.bifurcation(s, "excitation.frequency_hz", [3.0, 6.0], skip=5, samples=3)
    assert repr(b) == "<vibrobot.Bifurcation excitation.frequency_hz from 3 to 6: 2 values x 3 samples of v1, 0 failed>"
    st = vibrobot.steady(s)
    assert repr(st).startswith("<vibrobot.Steady centrifugal: ")
    pytest.importorskip("pandas")
    df = b.to_pandas()
    assert list(df.columns) == ["excitation.frequency_hz", "sample", "v1"] and len(df) == 6
    assert same_column(df["v1"].to_numpy(), b.samples[:, :, 0].ravel())


def test_a_sweep_reports_its_progress():
    calls = []
    s = vibrobot.Scenario.load(FIG6)
    t = vibrobot.sweep(s, {"excitation.frequency_hz": [3.0, 4.0, 5.0]}, progress=lambda done, total: calls.append((done, total)))
    assert t.rows == 3 and calls and calls[-1] == (3, 3)
    assert all(total == 3 and 0 <= done <= 3 for done, total in calls)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    with pytest.raises(TypeError, match="progress = 'yes'"):
        vibrobot.sweep(s, {"excitation.frequency_hz": [3.0]}, progress="yes")


def test_an_exception_in_the_progress_callback_stops_the_sweep():
    def fail(done, total):
        raise RuntimeError("stop here")

    s = vibrobot.Scenario.load(FIG6)
    with pytest.raises(RuntimeError, match="stop here"):
        vibrobot.sweep(s, {"excitation.frequency_hz": list(np.linspace(3, 6, 4))}, threads=1, progress=fail)


def test_progress_true_without_tqdm_prints_lines(capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_tqdm(name, *args, **kwargs):
        if name.startswith("tqdm"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_tqdm)
    vibrobot.sweep(vibrobot.Scenario.load(FIG6), {"excitation.frequency_hz": [3.0, 4.0]}, progress=True)
    assert "vibrobot sweep: 2 of 2 points" in capsys.readouterr().err
