"""Estimate before allocating, refuse in one line (issue 14, items 1-2): the memory budget,
the cost models, the streamed grids."""

from __future__ import annotations

import io
import tracemalloc

import numpy as np
import pytest

from granmix import Mixture, ParameterError, diffusion_coefficients
from granmix import resources as R
from granmix.quadrature.engine import paired_collision_nodes
from granmix.quadrature.laguerre import pair_bracket_cost


@pytest.fixture(autouse=True)
def _budget_reset(monkeypatch):
    monkeypatch.delenv("GRANMIX_MAX_MEMORY", raising=False)
    R.set_memory_budget(None)
    yield
    R.set_memory_budget(None)


def test_sizes_parse_and_print():
    assert R.parse_size("500M") == 500 * 2**20
    assert R.parse_size("1.5g") == int(1.5 * 2**30)
    assert R.parse_size("2TiB") == 2 * 2**40
    assert R.parse_size(4096) == 4096
    for bad in ("", "12Q", "-1G", "0", "inf", "nan", True):
        with pytest.raises(ParameterError, match="max_memory"):
            R.parse_size(bad)
    assert R.format_bytes(3.2 * 2**40) == "3.2 TB" and R.format_bytes(512) == "512 B"


def test_budget_sources_and_the_one_line_refusal(monkeypatch):
    avail = R.available_memory()
    assert avail is None or avail > 0
    R.check_memory(1.0, "one byte")  # fits
    monkeypatch.setenv("GRANMIX_MAX_MEMORY", "1M")
    assert R.memory_budget() == (2**20, "GRANMIX_MAX_MEMORY")
    R.set_memory_budget("2M")  # the option wins over the environment
    assert R.memory_budget() == (2 * 2**20, "--max-memory")
    with pytest.raises(R.ResourceError) as info:
        R.check_memory(3 * 2**20, "the thing", "try less")
    text = str(info.value)
    assert text == ("the thing needs about 3.0 MB of memory (--max-memory 2.0 MB; --max-memory "
                    "or GRANMIX_MAX_MEMORY sets the budget); try less")
    assert "\n" not in text and isinstance(info.value, ParameterError)


@pytest.mark.parametrize("d, order, cumulants", [(2, 3, False), (2, 6, True), (3, 1, False),
                                                 (3, 4, False), (3, 5, True), (4, 3, False)])
def test_the_bracket_cost_counts_the_nodes_of_the_rule(d, order, cumulants):
    nodes, peak, seconds = pair_bracket_cost(d, order, cumulants)
    degree = 4 * order - 2 + (4 if cumulants else 0)
    assert nodes == paired_collision_nodes(d, degree).weight.size
    assert peak >= 8 * nodes * (6 * order + 30) and seconds > 0


def test_an_order_beyond_the_budget_is_refused_before_it_is_assembled():
    m = Mixture(3, 0.3, 2.0, 1.5, 0.8, 0.7, 0.9)
    with pytest.raises(R.ResourceError, match=r"^Sonine order N = 40 \(d = 3\) needs about "
                                              r"3\.2 TB of memory .* about 14\.\d h per point"):
        R.set_memory_budget("64G")
        diffusion_coefficients(m, 40)
    R.set_memory_budget("10M")
    with pytest.raises(R.ResourceError, match="Sonine order N = 6"):
        diffusion_coefficients(m, 6, reference="hcs_cumulants")
    diffusion_coefficients(m, 2)  # the closed forms need no brackets


def test_the_results_of_a_huge_grid_held_whole_are_refused():
    R.set_memory_budget("1M")
    grid = Mixture.create(3, np.linspace(0, 1, 200)[:, None], np.linspace(0.5, 2, 200))
    with pytest.raises(R.ResourceError, match="the results of 40,000 points"):
        diffusion_coefficients(grid, 2)


def test_dsmc_particle_arrays_are_estimated_before_the_pilot():
    from granmix.dsmc import policy

    mix = Mixture.create(3, 0.0, 2.0, alpha=0.8)
    with pytest.raises(R.ResourceError, match=r"particles=10,000,000,000 \(20,000,000,000 "
                                              r"simulated, 2 replica\(s\) at once\)"):
        policy.plan_run(mix, "tracer", (0,), particles=10**10)  # no pilot is run first
    need = 2 * 10**6 * policy.particle_bytes(3) * 2
    R.set_memory_budget(int(need) - 1)
    with pytest.raises(R.ResourceError):
        policy.check_particle_memory(mix, "tracer", 10**6, 2)
    R.set_memory_budget(int(need) + 1)
    policy.check_particle_memory(mix, "tracer", 10**6, 2)


def test_a_phase_diagram_resolution_beyond_the_budget_is_refused():
    from granmix.segregation_diagram import phase_diagram

    R.set_memory_budget("100M")
    with pytest.raises(R.ResourceError, match="a phase diagram of 100000 x 100000 points"):
        phase_diagram(dimension=3, mole_fraction=0.5, alpha_11=0.8, alpha_22=0.8,
                      alpha_12=0.8, resolution=100_000)


# ------------------------------------------------------------------------- grids and streams
def _grid(**axes):
    from granmix.tables import ParameterGrid

    return ParameterGrid(axes)


def test_the_grid_is_the_meshgrid_of_its_axes_in_every_chunking():
    axes = {"dimension": [2, 3], "mole_fraction": [0.0, 0.3, 1.0], "mass_ratio": [0.5, 4.0],
            "alpha": [0.6, 0.9, 1.0], "alpha_12": [0.7, 0.8]}
    grid = _grid(**axes)
    mesh = [g.ravel() for g in np.meshgrid(*axes.values(), indexing="ij")]
    assert grid.size == mesh[0].size == 72 and grid.shape == (2, 3, 2, 3, 2)
    for size in (1, 7, 72, 1000):
        parts = list(grid.chunks(size))
        assert all(p.size <= size for p in parts)
        cat = {k: np.concatenate([np.reshape(p.as_dict()[k], -1) for p in parts])
               for k in ("dimension", "mole_fraction", "mass_ratio", "alpha_11", "alpha_22",
                         "alpha_12")}
        assert np.array_equal(cat["dimension"], mesh[0])
        assert np.array_equal(cat["mole_fraction"], mesh[1])
        assert np.array_equal(cat["mass_ratio"], mesh[2])
        assert np.array_equal(cat["alpha_11"], mesh[3]) and np.array_equal(cat["alpha_22"],
                                                                           mesh[3])
        assert np.array_equal(cat["alpha_12"], mesh[4])


def test_a_grid_is_validated_and_sized_before_any_point_is_made():
    with pytest.raises(ParameterError, match="alpha must be a finite number in"):
        _grid(alpha=[0.5, 1.5])
    with pytest.raises(ParameterError, match=r"dimension must be an integer >= 2, got \[1\.0\]"):
        _grid(dimension=[1])
    with pytest.raises(ParameterError, match=r"the parameter grid has 1e\+14 points"):
        _grid(mole_fraction=np.linspace(0, 1, 10**4), mass_ratio=np.ones(10**5),
              diameter_ratio=np.ones(10**5))
    R.set_memory_budget("1M")
    with pytest.raises(R.ResourceError, match="a grid of 1,000,000 points held at once.*"
                                              "--format csv or json streams any grid"):
        _grid(mole_fraction=np.linspace(0, 1, 1000), mass_ratio=np.linspace(1, 2, 1000)
              ).mixture()


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_the_streamed_writer_writes_what_the_whole_writer_writes(fmt):
    from granmix.cli.options import write_row_stream, write_rows
    from granmix.tables import coefficient_rows

    mix = Mixture.create(3, np.array([0.0, 0.2, 1.0]), np.array([0.5, 5.0])[:, None],
                         alpha=0.2)  # flagged points too (NaN -> null / nan)
    rows = coefficient_rows(Mixture(*(np.reshape(v, -1) for v in mix.as_dict().values())))
    whole, parts = io.StringIO(), io.StringIO()
    write_rows(rows, fmt, whole)
    n = write_row_stream([rows[:1], [], rows[1:4], rows[4:]], fmt, parts)
    assert n == len(rows) and parts.getvalue() == whole.getvalue()
    empty_whole, empty_parts = io.StringIO(), io.StringIO()
    write_rows([], fmt, empty_whole)
    assert write_row_stream([[], []], fmt, empty_parts) == 0
    assert empty_parts.getvalue() == empty_whole.getvalue()


class _Sink(io.TextIOBase):
    def write(self, s):
        return len(s)


def test_streaming_a_grid_takes_constant_memory(monkeypatch):
    """Eight times the points, the same peak (Python allocations, tracemalloc)."""
    import granmix.tables as T
    from granmix.cli import options

    monkeypatch.setattr(T, "ROWS_PER_CHUNK", 500)
    monkeypatch.setattr(options.sys, "stdout", _Sink())
    peaks = []
    for n in (1000, 8000):
        grid = _grid(mole_fraction=np.linspace(0, 1, n // 10), mass_ratio=np.linspace(1, 4, 10))
        tracemalloc.start()
        options.emit_grid(grid, T.coefficient_rows, "csv", "t", show_warnings=False)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] < 1.5 * peaks[0], peaks


def test_cli_streams_big_grids_refuses_big_tables_and_resets_the_budget(monkeypatch, capsys):
    import granmix.tables as T
    from granmix.cli import main

    monkeypatch.setattr(T, "ROWS_PER_CHUNK", 7)
    args = ["coefficients", "--mole-fraction", "0:1:5", "--mass-ratio", "0.5,2,8", "--alpha",
            "0.2:1:3"]
    outs = {}
    for chunk in (7, 10**6):
        monkeypatch.setattr(T, "ROWS_PER_CHUNK", chunk)
        for fmt in ("csv", "json"):
            assert main(args + ["--format", fmt]) == 0
            outs[chunk, fmt] = capsys.readouterr()
    for fmt in ("csv", "json"):  # 45 points in 7 chunks: the same output and warnings
        assert outs[7, fmt].out == outs[10**6, fmt].out
        assert outs[7, fmt].err == outs[10**6, fmt].err and "warning:" in outs[7, fmt].err
    assert main(["coefficients", "--mole-fraction", "0:1:200", "--mass-ratio", "1:2:100"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: --format table: a table of 20,000 rows is too large to print")
    assert "--format csv or --format json" in err and err.count("\n") == 1
    assert main(["coefficients", "--mass-ratio", "1:2:100000000000"]) == 2
    assert "--mass-ratio 1:2:100000000000 (100,000,000,000 values) needs about 1.5 TB" in \
        capsys.readouterr().err
    assert main(["coefficients", "--order", "9", "--max-memory", "1M"]) == 2
    assert "(--max-memory 1.0 MB;" in capsys.readouterr().err
    assert main(["coefficients", "--order", "3"]) == 0  # the budget is this invocation's only
    assert R.memory_budget()[1] != "--max-memory"
