from landscape.views import plots
from landscape.sampling.quench import sample_quench

PNG = b"\x89PNG\r\n\x1a\n"


def test_energy_probability_and_counts_pngs(catalog_12_6, tmp_path):
    entry = catalog_12_6.entries[(3, 3)]
    sample = sample_quench(entry, catalog_12_6.potential, catalog_12_6.settings, 1000, 3, "s")
    out = tmp_path / "ep.png"
    rho, p = plots.energy_probability(catalog_12_6, entry, sample, str(out))
    assert out.read_bytes()[:8] == PNG and out.stat().st_size > 10_000
    assert -1 <= rho <= 1 and 0 <= p <= 1
    out2 = tmp_path / "counts.png"
    plots.class_counts([catalog_12_6], str(out2))
    assert out2.read_bytes()[:8] == PNG


def test_thermo_shows_an_equilibrium_sample_beside_harmonic(catalog_12_6, tmp_path):
    """The replica sample's occupations and C(T) are drawn as points with error bars over the harmonic lines."""
    import copy

    import matplotlib.pyplot as plt
    import numpy as np

    from landscape.sampling.run import run_protocol
    entry = copy.deepcopy(catalog_12_6.entries[(2, 2)])
    entry.samples.update(run_protocol(entry, catalog_12_6.potential, catalog_12_6.settings, "equilibrium", 200, 1,
                                      "re", {"temperature": 0.1, "replicas": 4, "t_max": 0.4}))
    drawn = []
    real_save = plots._save
    plots._save = lambda fig, out, dpi: (drawn.append(fig), real_save(fig, out, dpi))
    try:
        out = tmp_path / "thermo.png"
        plots.thermo(catalog_12_6, entry, np.linspace(0.02, 0.5, 50), str(out))
    finally:
        plots._save = real_save
    assert out.read_bytes()[:8] == PNG
    top, bottom = drawn[0].axes
    assert len(top.containers) == 1 and len(bottom.containers) == 1        # one errorbar set per panel
    assert "re (replica energies)" in [t.get_text() for t in bottom.get_legend().get_texts()]
    plt.close("all")
