"""No case fails to drill without a word: an S-shaped well made from the vertical stick-slip
case with the thesis's `separate` wall friction hangs its weight on the wall, and the run says
that the auto-driller's WOB was not reached and why; with `combined` friction (rotation relieves
the axial drag, the default of a scenario that does not say) the same well drills."""

from drillsim_run import SCENARIOS, drillsim

VERTICAL = (SCENARIOS / "vertical-stick-slip.toml").read_text()
BOTTOM = '''[[well.survey]]
md = 1800.0                         # vertical section (KOP of the real well at 1720 m)
inclination = 0.0
azimuth = 0.0
'''
# KOP 500 m, 30° held from 800 to 1200 m, back to vertical by 1500 m, TD 1800 m.
S_WELL = "".join(
    f"[[well.survey]]\nmd = {md}\ninclination = {inc}\nazimuth = 0.0\n\n"
    for md, inc in [(500.0, 0.0), (800.0, 30.0), (1200.0, 30.0), (1500.0, 0.0), (1800.0, 0.0)]
)


def s_well(tmp_path, friction):
    assert BOTTOM in VERTICAL
    text = VERTICAL.replace(BOTTOM, S_WELL).replace('mode = "separate"', f'mode = "{friction}"', 1)
    path = tmp_path / f"s-well-{friction}.toml"
    path.write_text(text.replace('name = "vertical-stick-slip"', f'name = "s-well-{friction}"'))
    return drillsim(None, tmp_path / friction, scenario=path, stop=40.0, window=5.0, monolithic=True)


def test_a_string_hanging_on_the_wall_is_named_and_combined_friction_drills(tmp_path):
    hung = s_well(tmp_path, "separate")
    assert hung.summary["mean_wob"] < 0.1 * 100e3, hung.summary["mean_wob"]
    unmet = [w for w in hung.summary["warnings"] if "asks 100.0 kN of WOB" in w]
    assert len(unmet) == 1 and 'mode = "separate"' in unmet[0], hung.summary["warnings"]
    drills = s_well(tmp_path, "combined")
    assert drills.summary["mean_wob"] > 0.8 * 100e3, drills.summary["mean_wob"]
    assert not [w for w in drills.summary["warnings"] if "of WOB" in w], drills.summary["warnings"]
