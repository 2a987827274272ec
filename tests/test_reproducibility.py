"""Config ``reproducibility`` (picker/reproducibility.py): the schema's modes, the pinned variables, and the
portable mode's promise checked by emulating a CPU with fewer features on this one."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from picker.config import Config, ConfigError, check_config, schema_default
from picker.config import cli as config_cli
from picker.reproducibility import (AVX2_ENV, CHECKED_ON, DETERMINISM, MODES, PINNED_NAMES, PORTABLE_ENV, ReproducibilityError,
                                    check_cpu, effective_settings, pin_environment, pinned_environment,
                                    unpinned_environment)
from picker.report.provenance import Provenance

ROOT = Path(__file__).resolve().parents[1]


def smoke_config(**overrides):
    config = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    config.update(overrides)
    return config


@pytest.mark.parametrize("mode", MODES)
def test_schema_accepts_each_mode(mode):
    config = check_config(smoke_config(reproducibility=mode), "smoke.yaml")
    assert Config.from_dict(config).reproducibility == mode


def test_schema_default_fills_the_mode():
    config = check_config(smoke_config(), "smoke.yaml")
    assert config["reproducibility"] == schema_default("reproducibility") in MODES
    assert Config.from_dict(config).reproducibility == schema_default("reproducibility")


def test_schema_rejects_another_mode_naming_value_and_accepted():
    with pytest.raises(ConfigError, match=re.escape("reproducibility: 'bitwise' is not one of ['portable', 'avx2', 'machine']")
                       + r".*accepted: \['portable', 'avx2', 'machine'\]"):
        check_config(smoke_config(reproducibility="bitwise"), "smoke.yaml")


def test_portable_pins_exactly_the_documented_variables():
    environ = {"HOME": "/home/x", "ATEN_CPU_CAPABILITY": "avx512", "MKL_CBWR": "AVX2"}
    before = dict(environ)
    assert pin_environment("portable", environ) == PORTABLE_ENV
    changed = {k for k in environ if environ[k] != before.get(k)}
    assert changed == set(PORTABLE_ENV) and environ["HOME"] == "/home/x"
    assert environ["ATEN_CPU_CAPABILITY"] == "default" and environ["MKL_CBWR"] == "COMPATIBLE"
    readme = (ROOT / "docs" / "reproducibility.md").read_text()
    section = readme[readme.index("## Reproducibility: avx2, portable or machine"):]
    assert [name for name in PINNED_NAMES if name not in section] == []  # every knob is described


def test_the_avx2_class_pins_its_variables_and_needs_avx2_and_fma():
    environ = {"ATEN_CPU_CAPABILITY": "avx512", "OPENBLAS_CORETYPE": "SkylakeX"}
    assert pin_environment("avx2", environ, flags={"avx2", "fma", "sse4_2"}) == AVX2_ENV
    assert environ["ATEN_CPU_CAPABILITY"] == "avx2" and environ["PICKER_BLAS"] == "numpy"
    check_cpu("avx2", {"avx2", "fma"})
    check_cpu("portable", set())  # portable and machine need nothing
    with pytest.raises(ReproducibilityError, match=r"reproducibility avx2 \(config key `reproducibility`\) needs a CPU "
                       r"with AVX2 and FMA; this one lacks FMA\. Accepted here: portable"):
        check_cpu("avx2", {"avx2", "sse4_2"})
    untouched = {"HOME": "/x"}
    with pytest.raises(ReproducibilityError, match="lacks AVX2, FMA"):
        pin_environment("avx2", untouched, flags={"sse2"})
    assert untouched == {"HOME": "/x"}  # refused before anything is set


def test_shell_exports_give_a_hand_run_the_same_pins():
    from picker.reproducibility import shell_exports

    lines = shell_exports("portable").splitlines()
    assert lines[0] == "export ATEN_CPU_CAPABILITY=default" and len(lines) == len(PORTABLE_ENV)
    assert "export NPY_DISABLE_CPU_FEATURES='X86_V3 X86_V4 AVX512_ICL AVX512_SPR'" in lines
    assert shell_exports("machine") == ""


def test_machine_mode_sets_nothing_and_an_unknown_mode_is_named():
    environ = {"ATEN_CPU_CAPABILITY": "avx2"}
    assert pin_environment("machine", environ) == {} and environ == {"ATEN_CPU_CAPABILITY": "avx2"}
    with pytest.raises(ReproducibilityError, match=r"mode 'fast' .*accepted: portable, avx2, machine"):
        pinned_environment("fast")


def test_numpy_pin_names_every_dispatch_target_of_this_numpy():
    """NPY_DISABLE_CPU_FEATURES must name numpy's dispatch targets; a numpy that renames them fails here."""
    from numpy._core._multiarray_umath import __cpu_dispatch__

    assert sorted(PORTABLE_ENV["NPY_DISABLE_CPU_FEATURES"].split()) == sorted(__cpu_dispatch__)


def test_config_json_records_the_settings_and_the_class(tmp_path, monkeypatch):
    for name, value in PORTABLE_ENV.items():
        monkeypatch.setenv(name, value)
    configfile, out = tmp_path / "portable.yaml", tmp_path / "config.json"
    configfile.write_text(yaml.safe_dump(smoke_config(reproducibility="portable")))
    assert config_cli.main([str(configfile), "--out", str(out)]) == 0
    recorded = json.loads(out.read_text())["reproducibility"]
    assert recorded["mode"] == "portable" and recorded["determinism"] == DETERMINISM["portable"]
    assert {k: v for k, v in recorded["env"].items() if k in PORTABLE_ENV} == PORTABLE_ENV and recorded["not_pinned"] == []
    assert recorded["matrix_products"] == "torch (MKL)"
    assert {"torch_cpu_capability", "torch_threads", "numpy_dispatch", "numpy_dispatch_active"} <= set(recorded)


def test_portable_settings_missing_from_the_environment_are_named():
    settings = effective_settings("portable", {"MKL_CBWR": "COMPATIBLE"})
    assert "ATEN_CPU_CAPABILITY" in settings["not_pinned"] and "MKL_CBWR" not in settings["not_pinned"]
    assert settings["determinism"] == DETERMINISM["machine"]


def test_report_states_mode_and_class():
    prov = Provenance(config={}, config_sha256="0", versions={}, git_commit="x", git_dirty=False, machine={}, stages=[],
                      reproducibility={"mode": "portable", "determinism": DETERMINISM["portable"], "not_pinned": []})
    assert prov.determinism == "portable: bitwise on any x86-64 CPU with these versions"
    assert "not recorded" in Provenance(config={}, config_sha256="0", versions={}, git_commit="x", git_dirty=False,
                                        machine={}, stages=[]).determinism
    checked = Provenance(config={}, config_sha256="0", versions={}, git_commit="x", git_dirty=False, machine={},
                         stages=[], reproducibility={"mode": "avx2", "determinism": DETERMINISM["avx2"],
                                                     "not_pinned": [], "checked_on": CHECKED_ON["avx2"]})
    assert checked.determinism.endswith("; checked on real: AMD EPYC (AVX-512); emulated: Intel Haswell-v4 (AVX2, no "
                                        "AVX-512); emulated: AMD EPYC-v1 (Zen 1, AVX2)")


def test_each_class_names_the_cpus_it_was_checked_on_and_records_them():
    """A promise only as far as checked: each class names real and emulated CPUs, the emulated ones by QEMU models
    that tests/portable/emulated.sh runs (a pre-AVX one for portable), and results/config.json records them."""
    script = (ROOT / "tests" / "portable" / "emulated.sh").read_text()
    for mode in ("portable", "avx2"):
        assert any(c.startswith("real: ") for c in CHECKED_ON[mode])
        for entry in CHECKED_ON[mode]:
            if entry.startswith("emulated: "):
                model = entry.split()[2]
                assert re.search(rf"^{mode.upper()}_MODELS=.*\b{re.escape(model)}\b", script, re.M), (mode, model)
    assert any("pre-AVX" in c for c in CHECKED_ON["portable"]) and CHECKED_ON["machine"] == []
    assert effective_settings("avx2", dict(AVX2_ENV))["checked_on"] == CHECKED_ON["avx2"]


# ---- the promise, by emulation: another CPU's dispatch levels on this one ----
PROBE = """
import hashlib, json, numpy as np, torch
from picker.reproducibility import activate
activate()  # as python -m picker does in every job
from picker.reproducibility import effective_settings
torch.set_num_threads(1)
g = torch.Generator().manual_seed(0)
a, b = torch.randn(128, 128, generator=g), torch.randn(128, 128, generator=g)
x = np.random.default_rng(0).standard_normal(4096)
w = torch.nn.init.orthogonal_(torch.empty(64, 64), generator=g)  # SB3's initialiser: a QR
print(json.dumps({"torch": (a @ b).tanh().sum().item().hex(), "numpy": hashlib.sha256(np.exp(x).tobytes()).hexdigest(),
                  "orth": hashlib.sha256(w.numpy().tobytes()).hexdigest(), "settings": effective_settings(MODE)}))
"""

#: the caller's environment on an older CPU, emulated: torch's baseline kernels and numpy's baseline loops
EMULATED_OLD_CPU = {"ATEN_CPU_CAPABILITY": "default", "NPY_DISABLE_CPU_FEATURES": PORTABLE_ENV["NPY_DISABLE_CPU_FEATURES"]}
#: an AVX2 CPU without AVX-512, emulated: torch's and numpy's AVX2 kernels, OpenBLAS's Haswell ones, MKL's AVX2 branch
#: (honoured on Intel CPUs; on AMD MKL falls back to its reproducible AUTO mode, which changes bits too: the QR)
EMULATED_AVX2_CPU = {"ATEN_CPU_CAPABILITY": "avx2", "NPY_DISABLE_CPU_FEATURES": AVX2_ENV["NPY_DISABLE_CPU_FEATURES"],
                     "OPENBLAS_CORETYPE": "Haswell", "MKL_CBWR": "AVX2", "MKL_ENABLE_INSTRUCTIONS": "AVX2"}


def probe(mode: str, caller: dict[str, str]) -> dict:
    """The probe's bits in a fresh process: the caller's environment (``caller`` over this one without any pinned
    variable), then ``mode``'s pins over it, as the Snakefile does."""
    environ = unpinned_environment() | caller
    pin_environment(mode, environ)
    out = subprocess.run([sys.executable, "-c", PROBE.replace("MODE", repr(mode))], env=environ, cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_portable_gives_the_same_bits_whatever_the_callers_cpu_level():
    native, old = probe("portable", {}), probe("portable", EMULATED_OLD_CPU)
    assert (native["torch"], native["numpy"]) == (old["torch"], old["numpy"])
    for run in (native, old):
        assert run["settings"]["not_pinned"] == [] and run["settings"]["torch_cpu_capability"] == "DEFAULT"
        assert run["settings"]["numpy_dispatch_active"] == []
        assert run["settings"]["determinism"] == DETERMINISM["portable"]


@pytest.mark.slow
def test_the_avx2_class_gives_the_same_bits_under_an_emulated_avx2_cpu_and_machine_mode_does_not():
    native, avx2_cpu = probe("avx2", {}), probe("avx2", EMULATED_AVX2_CPU)
    keys = ("torch", "numpy", "orth")
    assert [native[k] for k in keys] == [avx2_cpu[k] for k in keys]
    for run in (native, avx2_cpu):
        assert run["settings"]["not_pinned"] == [] and run["settings"]["torch_cpu_capability"] == "AVX2"
        assert run["settings"]["matrix_products"] == "numpy (OpenBLAS)"
        assert run["settings"]["determinism"] == DETERMINISM["avx2"]
    # the emulation changes the bits of the CPU's own choice, so the equality above is not for want of an effect
    assert [probe("machine", {})[k] for k in keys] != [probe("machine", EMULATED_AVX2_CPU)[k] for k in keys]


@pytest.mark.slow
def test_machine_mode_bits_follow_the_cpu_level():
    native, old = probe("machine", {}), probe("machine", EMULATED_OLD_CPU)
    if native["settings"]["torch_cpu_capability"] == "DEFAULT" and not native["settings"]["numpy_dispatch_active"]:
        pytest.skip("this CPU's native level is the baseline already: nothing to emulate")
    assert old["settings"]["torch_cpu_capability"] == "DEFAULT"
    # expected to differ: the reason portable mode exists (issue 21); equal bits here would make it pointless
    assert (native["torch"], native["numpy"]) != (old["torch"], old["numpy"])
