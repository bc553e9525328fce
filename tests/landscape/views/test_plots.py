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
