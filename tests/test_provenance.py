from importlib import metadata

import prr3
from prr3.article.provenance import PACKAGES, provenance, versions


def test_versions_are_the_installed_ones():
    v = versions()
    assert v["prr3"] == prr3.__version__
    for name in PACKAGES:
        assert v[name] == metadata.version(name)


def test_provenance_line_names_every_package():
    line = provenance()
    assert line.startswith("computed with prr3 ")
    assert all(f"{name} " in line for name in PACKAGES)
