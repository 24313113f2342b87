"""Accessory load (eco_sim.models.accessory): its torque law, its effect on the engine (eq 3a), and
a default of 0 W that leaves every result as it is."""

import dataclasses
from pathlib import Path

import pytest

from eco_sim import description as D
from eco_sim.framework.simulator import Simulator
from eco_sim.models.accessory import AccessoryLoadBlock, accessory_torque_nm
from eco_sim.models.engine_map import EngineMap
from eco_sim.models.parameters import AccessoryParams, RoadParams, VehicleParams
from eco_sim.models.road import Road
from eco_sim.models.vehicle import DriverInputBlock

REPO = Path(__file__).resolve().parents[2]


def test_torque_is_power_over_speed_above_the_full_power_speed_and_fades_below():
    assert accessory_torque_nm(200.0, 1000.0, 50.0) == 5.0            # P/ω
    assert accessory_torque_nm(50.0, 1000.0, 50.0) == 20.0            # continuous at ω_acc
    assert accessory_torque_nm(25.0, 1000.0, 50.0) == 10.0            # (P/ω_acc)(ω/ω_acc)
    assert accessory_torque_nm(0.0, 1000.0, 50.0) == 0.0
    assert accessory_torque_nm(-10.0, 1000.0, 50.0) == 0.0
    block = AccessoryLoadBlock("accessory", AccessoryParams(power_w=1000.0))
    assert block.output((100.0, 200.0, 1.0)) == (95.0,)                # T_e − T_acc
    assert block.report(0.0, None, (100.0, 200.0, 1.0), None) == (5.0, 1000.0)   # T_acc, T_acc ω_e
    # the engine stalled, cranking or stopped (engine_running 0): the loads are off
    assert block.output((30.0, 200.0, 0.0)) == (30.0,)
    assert block.report(0.0, None, (30.0, 200.0, 0.0), None) == (0.0, 0.0)


def _vehicle_sim(power_w, subsystems=D.VEHICLE, speed_rad_s=200.0):
    v = VehicleParams()
    v = dataclasses.replace(v, accessory=AccessoryParams(power_w=power_w),
                            engine=dataclasses.replace(v.engine, initial_speed_rad_s=speed_rad_s))
    setup = D.Setup(v, Road.from_params(RoadParams()),
                    EngineMap.from_json(REPO / "config/engines/2L_Turbo_Gasoline.json"),
                    D.initial_conditions(v), DriverInputBlock("driver"), v.tyre.model)
    sim = Simulator(D.build_diagram(setup, subsystems)[0], step_ns=100_000)
    return sim, sim.create_context(), v


def test_the_load_decelerates_a_free_engine_by_p_over_i_omega():
    """In neutral the crankshaft is free (eq 3a with T_cl = 0): the load adds
    ω̇ = −P / (I_e ω_e). Over 1 ms from 200 rad/s with 2 kW: −10 rad/s² (stated within 0.1 %,
    the engine speed and so T_acc change by 0.005 % over the interval)."""
    sim0, c0, v = _vehicle_sim(0.0)
    sim1, c1, _ = _vehicle_sim(2000.0)
    sim0.advance(c0, 10)
    sim1.advance(c1, 10)
    dw = c1.get("drivetrain.engine_speed_rad_s") - c0.get("drivetrain.engine_speed_rad_s")
    expected = -2000.0 / (v.engine.inertia_kg_m2 * 200.0) * 1e-3
    assert dw == pytest.approx(expected, rel=1e-3)
    assert c1.get("accessory.accessory_power_w") == pytest.approx(2000.0)


def test_zero_power_changes_no_result_bit():
    without = [s for s in D.VEHICLE if s is not D.ACCESSORY]
    sim_a, ca, _ = _vehicle_sim(0.0)
    sim_b, cb, _ = _vehicle_sim(0.0, without)
    ca.set_source_state("driver", (0.4, 0.0, 1.0, 0.0, 0.0))
    cb.set_source_state("driver", (0.4, 0.0, 1.0, 0.0, 0.0))
    sim_a.advance(ca, 20000)
    sim_b.advance(cb, 20000)
    for name in sim_b.diagram.signal_names:
        assert repr(ca.get(name)) == repr(cb.get(name)), name
    assert cb.get("body.speed_m_s") > 1.0                              # it did drive off


def test_a_vehicle_file_written_before_the_accessory_load_still_loads(tmp_path):
    """Vehicle files (and recorded drives) from before the section have no `accessory:`: they load
    with its defaults, 0 W, instead of failing on a missing key."""
    import shutil
    from eco_sim.config.loader import load
    src = REPO / "config/vehicles"
    for d in ("engines", "gearsets", "tyres"):
        shutil.copytree(REPO / "config" / d, tmp_path / d)
    (tmp_path / "vehicles").mkdir()
    text = (src / "eco_academy_table3.yaml").read_text()
    old = text[:text.index("\naccessory:")] + "\n"
    (tmp_path / "vehicles" / "old.yaml").write_text(old)
    v = load(VehicleParams, tmp_path / "vehicles" / "old.yaml")
    assert v.accessory == AccessoryParams() and v.accessory.power_w == 0.0


def test_the_hatchbacks_700_w_is_the_vehicles_one_accessory_load():
    """The hatchback's alternator load is its `accessory:` section (700 W, full power from half
    its idle speed); the engine has no load of its own. The engine block gives T_e, the accessory
    block T_e − T_acc to the drivetrain and the shift indicator, /engine/state carries that
    crankshaft torque and T_acc, and the idle controller holds idle against it."""
    from eco_sim.config.loader import load
    from eco_sim.models.parameters import EngineParams
    hatch = load(VehicleParams, REPO / "config/vehicles/hatchback.yaml")
    assert hatch.accessory == AccessoryParams(power_w=700.0, full_power_speed_rad_s=41.785)
    assert hatch.accessory.full_power_speed_rad_s == 0.5 * hatch.engine.idle_speed_rad_s
    assert not any("accessory" in f.name for f in dataclasses.fields(EngineParams))
    engine_topic = D.ENGINE.topics[0]
    assert engine_topic.fields["engine_torque_nm"] == "accessory.crankshaft_torque_nm"
    assert engine_topic.fields["accessory_torque_nm"] == "accessory.accessory_torque_nm"
    conn = D.wiring(D.VEHICLE)
    assert conn["drivetrain.engine_torque_nm"] == "accessory.crankshaft_torque_nm"
    assert conn["shift_indicator.engine_torque_nm"] == "accessory.crankshaft_torque_nm"
    assert conn["accessory.engine_torque_nm"] == "engine.engine_torque_nm"
    assert conn["accessory.engine_running"] == "ecu.engine_running"
    # running at 2000 rev/min: T_acc = P/ω_e, and the drivetrain gets T_e − T_acc
    setup = D.Setup(hatch, Road.from_params(RoadParams()), EngineMap.from_json(hatch.engine.map_file),
                    D.initial_conditions(hatch), DriverInputBlock("driver"), hatch.tyre.model)
    diagram = D.build_diagram(setup)[0]
    sim = Simulator(diagram, step_ns=5_000_000)
    ctx = sim.create_context()
    sim.advance(ctx, 200)                               # 1 s at idle in neutral
    w = ctx.get("drivetrain.engine_speed_rad_s")
    assert w == pytest.approx(hatch.engine.idle_speed_rad_s, rel=0.01)   # idle holds the load
    t_acc = ctx.get("accessory.accessory_torque_nm")
    assert t_acc == pytest.approx(700.0 / w, rel=1e-12)
    assert ctx.get("accessory.crankshaft_torque_nm") == ctx.get("engine.engine_torque_nm") - t_acc


def test_an_engine_file_with_the_old_accessory_key_says_where_it_moved(tmp_path):
    """`accessory_power_w` in an engine file (where the load lived before it became a subsystem):
    a config error naming file, line and field, and where the load is now."""
    import shutil
    from eco_sim.config.loader import load
    from eco_sim.errors import ConfigError
    for d in ("engines", "gearsets", "tyres", "vehicles"):
        shutil.copytree(REPO / "config" / d, tmp_path / d)
    engine = tmp_path / "engines" / "2l_turbo_gasoline.yaml"
    engine.write_text(engine.read_text() + "accessory_power_w: 700.0\n")
    with pytest.raises(ConfigError, match=r"2l_turbo_gasoline\.yaml:\d+: field "
                                          r"'engine\.accessory_power_w'.*it moved: .*accessory\.power_w"):
        load(VehicleParams, tmp_path / "vehicles" / "eco_academy_table3.yaml")
