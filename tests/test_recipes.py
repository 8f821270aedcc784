"""The recipes of docs/design.md ("A new output", "A new parameter"), followed in a copy of the
sources: a toy kernel parameter and two toy kernel-computed outputs (one of the engine's
evaluation, one of each bearing's film values) added by editing exactly the files the recipes
name, then used by both engines, the FMU's interface, the kernel's contract and the reference
page (as test_film_registry adds a toy theory through the registry alone)."""
from pathlib import Path
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]

# file (relative to the copy) -> [(text there, text it becomes)]: the recipes' edits, file by file
EDITS = {
    # a new kernel parameter, 1: its value in the parameter file, with its unit and reasoning
    "models/table1.toml": [(
        'gas_viscosity = "1.3e-5 Pa.s"',
        'toy_gain = 1.5                      # a toy: the gain of the toy pressure output (tests/test_recipes.py)\n'
        'gas_viscosity = "1.3e-5 Pa.s"')],
    "fmu_src/compressor/declarations.py": [
        # a new kernel parameter, 2: its declaration, with where the kernel takes it from
        ('    Parameter("gas.gas_viscosity",',
         '    Parameter("gas.toy_gain", "1", ">0", (0.1, 10.0), "Gain of the toy pressure", fmu="toy_gain", kernel="config"),\n'
         '    Parameter("gas.gas_viscosity",'),
        # a new output, 1: the value the engines compute (of the evaluation; of the film values)...
        ('    Field("applied_torque", "N.m", "shaft torque in effect (input or motor curve)"),\n',
         '    Field("applied_torque", "N.m", "shaft torque in effect (input or motor curve)"),\n'
         '    Field("toy_pressure", "Pa", "the cylinder pressure times the toy gain"),\n'),
        ('    Field("contact_friction_torque", "N.m", "asperity friction torque on the journal, against the rotation"),\n',
         '    Field("contact_friction_torque", "N.m", "asperity friction torque on the journal, against the rotation"),\n'
         '    Field("toy_film", "m", "twice the minimum film thickness"),\n'),
        # ... and the outputs themselves, at the end of the FMU's outputs
        ('           "revolution", initial_depends_on=()),\n)',
         '           "revolution", initial_depends_on=()),\n'
         '    Output("toy_pressure", "Pa", "Cylinder pressure times the toy gain", "engine"),\n'
         '    per_bearing(Output("{b}_toy_film", "m", "Twice the minimum film of the {b} bearing", "film", "toy_film")),\n)'),
    ],
    # a new output, 2: the C computation (its value of the evaluation in outputs(), of the film in film())
    "fmu_src/compressor/kernel/system.c": [(
        "    out[OUTPUT_APPLIED_TORQUE] = shaft_torque(kernel, s.dtheta);\n",
        "    out[OUTPUT_APPLIED_TORQUE] = shaft_torque(kernel, s.dtheta);\n"
        "    out[OUTPUT_TOY_PRESSURE] = kernel->cfg.toy_gain * p;   /* the toy parameter's use in C */\n")],
    "fmu_src/compressor/kernel/films.c": [(
        "    f->contact_friction_torque = asperity;\n",
        "    f->contact_friction_torque = asperity;\n    f->toy_film = 2.0 * f->h_min;\n")],
    # a new output, 3: the Python computation (system.evaluate; JournalBearing.film)
    "fmu_src/compressor/system.py": [(
        "                          discharge_valve_lift=gas.discharge_lift, films=films)",
        "                          discharge_valve_lift=gas.discharge_lift,\n"
        "                          toy_pressure=self.params.gas.toy_gain * pressure, films=films)")],
    "fmu_src/compressor/bearings.py": [(
        "                          contact.force, contact.pressure_max, contact.film_parameter, asperity)",
        "                          contact.force, contact.pressure_max, contact.film_parameter, asperity,\n"
        "                          2.0 * self.clearance * (1.0 - eps))")],
}

CHECKS = """
import math
from compressor import kernel_contract, variables_page
from compressor.interface import all_variables
from compressor.model import CompressorModel
from compressor.parameters import load_parameters

params = load_parameters("table1")
assert params.gas.toy_gain == 1.5
runs = {}
for engine in ("native", "python"):
    model = CompressorModel(params.replace(integrator__engine=engine))
    assert model.engine == engine, model.kernel_problem
    model.advance_to(3e-3)
    runs[engine] = out = model.outputs()
    assert out["toy_pressure"] == 1.5 * out["cylinder_pressure"], out["toy_pressure"]
    for b in ("upper", "lower"):
        assert out[f"{b}_toy_film"] == 2.0 * out[f"{b}_h_min"], (b, out[f"{b}_toy_film"])
for name in ("toy_pressure", "upper_toy_film", "lower_toy_film", "upper_h_min"):
    assert math.isclose(runs["native"][name], runs["python"][name], rel_tol=1e-9), name
variables = {v.name: v for v in all_variables()}
assert variables["toy_gain"].kind == "parameter" and variables["toy_gain"].start == 1.5
assert variables["toy_gain"].key == "gas.toy_gain"
assert variables["upper_toy_film"].unit == "m" and variables["upper_toy_film"].kind == "output"
assert variables["toy_pressure"].description == "Cylinder pressure times the toy gain"
assert list(variables)[-3:] == ["toy_pressure", "upper_toy_film", "lower_toy_film"]
header = kernel_contract.header()
for name in ("X(double, toy_gain, CFG_TOY_GAIN)", "OUTPUT_TOY_PRESSURE,", "X(double, toy_film, FILM_TOY_FILM)"):
    assert name in header, name
page = variables_page.markdown()
assert "| `gas.toy_gain` | 1 | >0 | 0.1 .. 10 | `toy_gain` |" in page and "| `lower_toy_film` | m | film |" in page
print("recipes hold")
"""


def _copy_with(tmp_path, edits):
    """A copy of the sources with `edits` ({file: [(old, new)]}) applied, and the environment of a
    fresh process that uses it (its own kernel cache)."""
    copy = tmp_path / "copy"
    ignore = shutil.ignore_patterns("__pycache__", "*.so", "*.dll", "crosscheck")
    shutil.copytree(ROOT / "fmu_src", copy / "fmu_src", ignore=ignore)
    shutil.copytree(ROOT / "models", copy / "models", ignore=ignore)
    for file, changes in edits.items():
        path = copy / file
        text = path.read_text()
        for old, new in changes:
            assert text.count(old) == 1, f"{file}: the recipe's anchor is not there once: {old!r}"
            text = text.replace(old, new)
        path.write_text(text)
    return {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(copy / "fmu_src"), "XDG_CACHE_HOME": str(tmp_path / "cache"),
            "HOME": str(tmp_path)}


def test_a_toy_parameter_and_toy_outputs_added_through_the_recipes_reach_both_engines_and_the_fmu(tmp_path):
    env = _copy_with(tmp_path, EDITS)
    done = subprocess.run([sys.executable, "-c", CHECKS], capture_output=True, text=True, timeout=600, env=env,
                          cwd=tmp_path)
    assert done.returncode == 0 and "recipes hold" in done.stdout, done.stdout[-2000:] + done.stderr[-4000:]


def test_a_declared_output_the_kernel_does_not_compute_is_refused_naming_it(tmp_path):
    without_c = {**EDITS, "fmu_src/compressor/kernel/films.c": []}   # the recipe's C step left out
    env = _copy_with(tmp_path, without_c)
    done = subprocess.run([sys.executable, "-c", CHECKS], capture_output=True, text=True, timeout=600, env=env,
                          cwd=tmp_path)
    assert done.returncode != 0
    assert "the kernel's cf_outputs did not compute upper_film.toy_film, lower_film.toy_film" in done.stderr


def test_a_declared_output_without_its_python_computation_is_refused_naming_it(tmp_path):
    without_python = {**EDITS, "fmu_src/compressor/system.py": []}   # the evaluation's Python step left out
    env = _copy_with(tmp_path, without_python)
    done = subprocess.run([sys.executable, "-c", CHECKS], capture_output=True, text=True, timeout=600, env=env,
                          cwd=tmp_path)
    assert done.returncode != 0 and "toy_pressure" in done.stderr.splitlines()[-1], done.stderr[-2000:]
