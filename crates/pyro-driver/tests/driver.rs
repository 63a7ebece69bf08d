//! The driver end to end: scene errors, composition, outputs, resume.

use pyro_driver::assemble;
use pyro_driver::checkpoint;
use pyro_driver::run::{self, RunOptions};
use pyro_driver::scene::LoadedScene;
use std::path::{Path, PathBuf};

fn scene(end: f64) -> String {
    format!(
        r#"name = "small_dam"
dimension = 2
[particles]
spacing = 0.02
resort_interval = 25
[physics]
gravity = [0.0, -9.81]
[time]
end = {end}
[output]
interval = 0.02
checkpoint_interval = 0.0
[[material]]
name = "water"
density = 1000.0
viscosity = 1.0e-3
sound_speed = 30.0
[[fluid_block]]
material = "water"
lo = [0.0, 0.0]
hi = [0.1, 0.2]
[tank]
lo = [0.0, 0.0]
hi = [0.4, 0.3]
"#
    )
}

fn temp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pyro_driver_test_{}_{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn load(src: &str) -> LoadedScene {
    LoadedScene::from_str(src, Path::new("small_dam.toml")).expect("valid scene")
}

/// Runs `scene(end)` straight to `end` into one folder, and to `mid` then
/// resumed to `end` into another; checks both took the same steps and
/// returns the folders and their final checkpoints.
fn straight_and_resumed(
    tag: &str,
    scene: impl Fn(f64) -> String,
    mid: f64,
    end: f64,
) -> (
    PathBuf,
    PathBuf,
    checkpoint::Checkpoint<2>,
    checkpoint::Checkpoint<2>,
) {
    let (straight, split) = (temp(&format!("{tag}_a")), temp(&format!("{tag}_b")));
    let quiet = |out: &Path| RunOptions {
        out: out.to_owned(),
        progress: false,
        max_steps: None,
    };
    let loaded = |t: f64| LoadedScene::from_str(&scene(t), Path::new("s.toml")).unwrap();
    let full = run::run_scene(&loaded(end), &quiet(&straight)).unwrap();
    run::run_scene(&loaded(mid), &quiet(&split)).unwrap();
    let resumed = run::resume(&split, false, Some(end)).unwrap();
    assert_eq!(resumed.steps, full.steps, "{tag}: step counts differ");
    let read = |d: &Path| {
        let p = d.join("checkpoint.bin");
        checkpoint::decode::<2>(&p, &checkpoint::read_bytes(&p).unwrap()).unwrap()
    };
    let (a, b) = (read(&straight), read(&split));
    (straight, split, a, b)
}

/// The last row of a run's diagnostics.csv, by column-name prefix.
fn last_diagnostics(dir: &Path) -> impl Fn(&str) -> f64 {
    last_row(&dir.join("diagnostics.csv"))
}

/// The last row of a CSV, by column name (its start).
fn last_row(path: &Path) -> impl Fn(&str) -> f64 + use<> {
    let diag = std::fs::read_to_string(path).unwrap();
    let header: Vec<String> = diag
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let last: Vec<f64> = diag
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap_or(f64::NAN))
        .collect();
    move |name: &str| last[header.iter().position(|h| h.starts_with(name)).unwrap()]
}

/// The particles of a checkpoint, encoded: equal bytes, equal state.
fn particle_bits(c: &checkpoint::Checkpoint<2>) -> Vec<u8> {
    bincode::serde::encode_to_vec(&c.fluid.particles, bincode::config::standard()).unwrap()
}

/// A `[[wall]]` inside a fluid block displaces the block's particles
/// there (0.04 x 0.04 m at dx 0.02: 4 sites).
#[test]
fn a_wall_displaces_the_fluid_it_overlaps() {
    let fluid = |src: &str| {
        let sim = pyro_driver::compiled::scheme::<2>(&load(src)).unwrap();
        let p = &sim.fluid.particles;
        (0..p.len()).filter(|&a| p.is_fluid(a)).count()
    };
    let plain = scene(0.1);
    let walled = format!("{plain}[[wall]]\nlo = [0.04, 0.08]\nhi = [0.08, 0.12]\n");
    assert_eq!(fluid(&plain) - fluid(&walled), 4);
}

/// A `[[wall]]` with `wall_condition = "free_slip"` marks exactly its own
/// particles for the viscous terms (`fields::FREE_SLIP_WALL`); a scene
/// without one carries no mark, and a no-slip wall in a free-slip scene is
/// refused by name.
#[test]
fn a_free_slip_wall_marks_only_its_particles() {
    let wall = "[[wall]]\nlo = [0.2, 0.1]\nhi = [0.24, 0.14]\nwall_condition = \"free_slip\"\n";
    let sim = pyro_driver::compiled::scheme::<2>(&load(&format!("{}{wall}", scene(0.1)))).unwrap();
    let p = &sim.fluid.particles;
    let marks = p
        .scalar(sph_fluid::fields::FREE_SLIP_WALL)
        .expect("a free-slip wall marks its particles");
    let inside = |a: usize| {
        let x = p.position[a];
        p.kind[a] == sph_fluid::ParticleKind::Boundary
            && (0.2..0.24).contains(&x[0])
            && (0.1..0.14).contains(&x[1])
    };
    let marked: Vec<usize> = (0..p.len()).filter(|&a| marks[a] == 1.0).collect();
    assert_eq!(marked.len(), 4, "2 x 2 sites at dx 0.02");
    assert!(marked.iter().all(|&a| inside(a)));
    assert!((0..p.len()).all(|a| marks[a] == 0.0 || marks[a] == 1.0));
    // Marked only where it changes something: a no-slip scene without one
    // carries none (`pure_fluid_scene_builds_only_the_fluid`), nor does a
    // free-slip scene, whose walls all take no part already.
    let free = scene(0.1).replace("[physics]\n", "[physics]\nwall_condition = \"free_slip\"\n");
    let sim = pyro_driver::compiled::scheme::<2>(&load(&format!("{free}{wall}"))).unwrap();
    assert!(
        sim.fluid
            .particles
            .scalar(sph_fluid::fields::FREE_SLIP_WALL)
            .is_none()
    );
    let e = LoadedScene::from_str(
        &format!("{free}{}", wall.replace("free_slip", "no_slip")),
        Path::new("small_dam.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("wall[0].wall_condition"), "{e}");
}

#[test]
fn pure_fluid_scene_builds_only_the_fluid() {
    let sim = pyro_driver::compiled::scheme::<2>(&load(&scene(0.1))).unwrap();
    assert_eq!(
        sim.models(),
        ["continuity", "pressure", "viscosity", "gravity"]
    );
    assert!(
        sim.fluid.particles.scalars.is_empty(),
        "no heat or gas fields allocated"
    );
    assert!(sim.transports.is_empty() && sim.phases.is_empty());
}

#[test]
fn run_writes_outputs_and_resume_is_bit_for_bit() {
    let (straight, split) = (temp("straight"), temp("split"));
    let quiet = |out: &Path| RunOptions {
        out: out.to_owned(),
        progress: false,
        max_steps: None,
    };
    let full = run::run_scene(&load(&scene(0.12)), &quiet(&straight)).unwrap();
    for f in [
        "particles.pvd",
        "particles_00000.vtu",
        "diagnostics.csv",
        "run.json",
        "checkpoint.bin",
    ] {
        assert!(straight.join(f).exists(), "{f} written");
    }
    let csv = std::fs::read_to_string(straight.join("diagnostics.csv")).unwrap();
    assert!(csv.starts_with("step,time,dt,dt_limiter,kinetic_energy,mass"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(straight.join("run.json")).unwrap()).unwrap();
    assert_eq!(json["status"], "finished");
    assert_eq!(json["steps"], full.steps);
    // A plotting script finds each VTU field's unit; a bare fluid has no model fields.
    assert_eq!(json["fields"]["pressure"], "Pa");
    assert!(json["fields"].get("temperature").is_none());
    // The hydrostatic split in force, though the scene leaves it out.
    assert_eq!(
        json["scene"]["physics"]["hydrostatic_split"]["fraction"],
        0.98
    );

    // Stop at t = 0.05 (past several re-sorts and step-size changes), resume to 0.12.
    let half = run::run_scene(&load(&scene(0.05)), &quiet(&split)).unwrap();
    assert!(half.steps > 50 && half.steps < full.steps);
    let resumed = run::resume(&split, false, Some(0.12)).unwrap();
    assert_eq!(resumed.steps, full.steps);
    let read = |d: &Path| {
        let p = d.join("checkpoint.bin");
        checkpoint::decode::<2>(&p, &checkpoint::read_bytes(&p).unwrap()).unwrap()
    };
    let (a, b) = (read(&straight), read(&split));
    let bits = |c: &checkpoint::Checkpoint<2>| {
        bincode::serde::encode_to_vec(&c.fluid.particles, bincode::config::standard()).unwrap()
    };
    assert!(
        bits(&a) == bits(&b),
        "resumed particle state differs from the uninterrupted run"
    );
    assert_eq!(a.fluid.dt.to_bits(), b.fluid.dt.to_bits());
    // The diagnostics of the resumed run continue without duplicate or missing rows.
    let rows = |d: &Path| {
        std::fs::read_to_string(d.join("diagnostics.csv"))
            .unwrap()
            .lines()
            .count()
    };
    assert_eq!(rows(&straight), rows(&split));
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

#[test]
fn damaged_checkpoints_are_refused_clearly() {
    let dir = temp("damaged");
    run::run_scene(
        &load(&scene(0.01)),
        &RunOptions {
            out: dir.clone(),
            progress: false,
            max_steps: None,
        },
    )
    .unwrap();
    let path = dir.join("checkpoint.bin");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = run::resume(&dir, false, None).unwrap_err().to_string();
    assert!(e.contains("truncated"), "{e}");
    std::fs::write(&path, b"GIF89a not a checkpoint at all").unwrap();
    let e = run::resume(&dir, false, None).unwrap_err().to_string();
    assert!(e.contains("not a pyro checkpoint"), "{e}");
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0xff;
    std::fs::write(&path, &flipped).unwrap();
    let e = run::resume(&dir, false, None).unwrap_err().to_string();
    assert!(e.contains("corrupt"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cli_rejects_a_malformed_scene_with_exit_2_and_writes_nothing() {
    let dir = temp("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        scene(0.1).replace("density = 1000.0", "density = -5.0"),
    )
    .unwrap();
    let out = dir.join("out");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_pyro"))
        .args(["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(status.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&status.stderr);
    assert!(
        msg.contains("material[0].density") && msg.contains("bad.toml:15"),
        "{msg}"
    );
    assert!(!out.exists(), "nothing written for a bad scene");
    let check = std::process::Command::new(env!("CARGO_BIN_EXE_pyro"))
        .args(["check", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}

fn heat_scene(end: f64, flow: bool) -> String {
    let physics = if flow {
        "gravity = [0.0, -9.81]"
    } else {
        "flow = false"
    };
    format!(
        r#"name = "hot_dam"
dimension = 2
[particles]
spacing = 0.02
resort_interval = 25
[physics]
{physics}
[heat]
[time]
end = {end}
dt_max = 2.0e-3
[output]
interval = 0.02
[[material]]
name = "slag"
density = 2800.0
viscosity = 0.3
sound_speed = 30.0
conductivity = 1.5
heat_capacity = 1200.0
latent_heat = 4.0e5
solidus = 1500.0
liquidus = 1600.0
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.1, 0.2]
temperature = 1650.0
[[wall]]
lo = [0.2, 0.0]
hi = [0.26, 0.06]
temperature = 300.0
conducting = true
[tank]
lo = [0.0, 0.0]
hi = [0.4, 0.3]
"#
    )
}

/// Resume with [heat], with and without flow: the enthalpy, temperature and
/// solid-fraction fields continue bit for bit, and the thermal columns too.
#[test]
fn heat_runs_resume_bit_for_bit() {
    for flow in [true, false] {
        let tag = if flow { "heat_flow" } else { "heat_noflow" };
        let (straight, split, a, b) =
            straight_and_resumed(tag, |end| heat_scene(end, flow), 0.04, 0.1);
        assert!(
            a.fluid
                .particles
                .scalar(sph_fluid::fields::ENTHALPY)
                .is_some()
        );
        assert!(
            particle_bits(&a) == particle_bits(&b),
            "flow = {flow}: resumed state differs"
        );
        let csv = |d: &Path| std::fs::read_to_string(d.join("diagnostics.csv")).unwrap();
        assert_eq!(
            csv(&straight),
            csv(&split),
            "flow = {flow}: diagnostics differ"
        );
        let _ = std::fs::remove_dir_all(&straight);
        let _ = std::fs::remove_dir_all(&split);
    }
}

fn pellet_scene(end: f64, extra: &str) -> String {
    format!(
        r#"name = "pellets"
dimension = 2
[particles]
spacing = 0.01
[physics]
gravity = [0.0, -9.81]
[heat]
[time]
end = {end}
cfl = 0.4
[output]
interval = 0.02
[output.snapshots]
width = 200
[[material]]
name = "bath"
density = 3000.0
viscosity = 0.5
sound_speed = 10.0
conductivity = 10.0
heat_capacity = 1000.0
[[material]]
name = "pellet"
density = 1500.0
sound_speed = 10.0
conductivity = 5.0
heat_capacity = 1500.0
[[fluid_block]]
material = "bath"
lo = [0.0, 0.0]
hi = [0.3, 0.2]
temperature = 1700.0
[tank]
lo = [0.0, 0.0]
hi = [0.3, 0.3]
[[pellet]]
shape = {{ kind = "cuboid", half_extents = [0.03, 0.02] }}
position = [0.1, 0.08]
rotation_deg = 15.0
material = "pellet"
temperature = 300.0
[[pellet_packing]]
shape = {{ kind = "ball", radius = 0.02 }}
count = 2
lo = [0.15, 0.02]
hi = [0.29, 0.15]
seed = 3
material = "pellet"
temperature = 300.0
{extra}
"#
    )
}

/// A run with pellets writes pellets.csv and PNG snapshots, and resumes
/// bit for bit (the pellets' state travels in the checkpoint).
#[test]
fn pellet_runs_write_tables_and_resume_bit_for_bit() {
    let (straight, split, a, b) =
        straight_and_resumed("pellets", |end| pellet_scene(end, ""), 0.03, 0.06);
    assert!(
        particle_bits(&a) == particle_bits(&b),
        "resumed particle state differs"
    );
    assert_eq!(a.phases, b.phases, "resumed pellet state differs");
    let table = |d: &Path| std::fs::read_to_string(d.join("pellets.csv")).unwrap();
    // The split run also keeps the rows its first part wrote on ending (one
    // per pellet, at a step the straight run has no row for); every other
    // row is the same, bit for bit.
    let (a_rows, b_rows) = (table(&straight), table(&split));
    let extra: Vec<&str> = b_rows.lines().filter(|l| !a_rows.contains(l)).collect();
    assert_eq!(extra.len(), 3, "{extra:?}");
    let kept: Vec<&str> = b_rows.lines().filter(|l| a_rows.contains(l)).collect();
    assert_eq!(kept, a_rows.lines().collect::<Vec<_>>());
    let t = table(&straight);
    let header = t.lines().next().unwrap();
    assert!(
        header.contains("mean_temperature [K]") && header.contains("omega [rad/s]"),
        "{header}"
    );
    // 3 pellets x 4 output times (0, 0.02, 0.04, 0.06).
    assert_eq!(t.lines().count(), 1 + 3 * 4, "{t}");
    let png = std::fs::read(straight.join("snapshots/frame_00003.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // The pellets heat up: the last mean temperature exceeds the first.
    let column = header
        .split(',')
        .position(|c| c == "mean_temperature [K]")
        .unwrap();
    let temps: Vec<f64> = t
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(2) == Some("1e0"))
        .map(|l| l.split(',').nth(column).unwrap().parse().unwrap())
        .collect();
    assert!(temps.last().unwrap() > &(temps[0] + 1.0), "{temps:?}");
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

#[test]
fn pellet_scene_errors_name_the_key_and_line() {
    let bad = |extra: &str| {
        assemble::summary(
            &LoadedScene::from_str(&pellet_scene(0.1, extra), Path::new("p.toml"))
                .unwrap_or_else(|e| panic!("{e}")),
        )
        .err()
        .map(|e| e.to_string())
    };
    // Overlapping the first pellet.
    let e = bad("[[pellet]]\nshape = { kind = \"ball\", radius = 0.02 }\nposition = [0.1, 0.08]\nmaterial = \"pellet\"\ntemperature = 300.0\n").unwrap();
    assert!(
        e.contains("overlaps pellet 1") && e.contains("p.toml:"),
        "{e}"
    );
    // Into the tank wall.
    let e = bad("[[pellet]]\nshape = { kind = \"ball\", radius = 0.02 }\nposition = [0.01, 0.1]\nmaterial = \"pellet\"\ntemperature = 300.0\n").unwrap();
    assert!(e.contains("overlaps a wall"), "{e}");
    // A 3D shape in 2D, and a missing radius.
    let e = bad("[[pellet]]\nshape = { kind = \"mesh\", file = \"x.obj\" }\nposition = [0.2, 0.1]\nmaterial = \"pellet\"\ntemperature = 300.0\n").unwrap();
    assert!(e.contains("is 3D"), "{e}");
    let e = bad("[[pellet]]\nshape = { kind = \"ball\" }\nposition = [0.2, 0.1]\nmaterial = \"pellet\"\ntemperature = 300.0\n").unwrap();
    assert!(e.contains("needs `radius`"), "{e}");
    // Unknown keys are refused at parse time, with the line.
    let e = LoadedScene::from_str(&pellet_scene(0.1, "[[pellet]]\nshape = { kind = \"ball\", radius = 0.01, colour = 1 }\nposition = [0.2, 0.1]\nmaterial = \"pellet\"\n"), Path::new("p.toml")).unwrap_err().to_string();
    assert!(e.contains("colour") && e.contains("p.toml:"), "{e}");
    // A missing temperature with [heat].
    let e = LoadedScene::from_str(&pellet_scene(0.1, "[[pellet]]\nshape = { kind = \"ball\", radius = 0.01 }\nposition = [0.2, 0.1]\nmaterial = \"pellet\"\n"), Path::new("p.toml")).unwrap_err().to_string();
    assert!(e.contains("temperature"), "{e}");
}

const GAS: &str = "[gas]\n[dissolved_gas]\n[reaction]\npreset = \"carbothermic\"\nactivation_energy = 60e3\npre_exponential = 1e6\ndissolved_fraction = 0.3\n";

/// Reacting pellets with the continuum gas and 30 % of the gas dissolving:
/// both ledgers close in diagnostics.csv, pellets.csv carries the gas
/// columns, and a resumed run matches the uninterrupted one bit for bit
/// (the ledgers, relaxed slip and swelling travel in the checkpoint).
#[test]
fn gas_runs_close_the_ledger_and_resume_bit_for_bit() {
    let scene = |end| {
        pellet_scene(end, GAS).replacen(
            "conductivity = 10.0\n",
            "conductivity = 10.0\ngas_diffusivity = 1e-6\n",
            1,
        )
    };
    let (straight, split, a, b) = straight_and_resumed("gas", scene, 0.03, 0.06);
    assert!(
        particle_bits(&a) == particle_bits(&b),
        "resumed particle state differs"
    );
    assert_eq!(a.phases, b.phases, "resumed pellet state differs");
    assert_eq!(a.transports, b.transports, "resumed gas state differs");
    // The ledger: generated = in bath + vented, and gas was made.
    let col = last_diagnostics(&straight);
    let (made, bath, vented) = (col("gas_generated"), col("gas_in_bath"), col("gas_vented"));
    assert!(made > 0.0, "no gas made");
    assert!(
        (made - bath - vented).abs() <= 1e-12 * made,
        "{made} {bath} {vented}"
    );
    // 30 % dissolved: 0.3 / 0.7 of what the gas model took, to round-off.
    let (dissolved, error) = (col("dissolved_gas"), col("dissolved_ledger_error"));
    assert!(
        (dissolved - made * 0.3 / 0.7).abs() <= 1e-9 * dissolved,
        "{dissolved} {made}"
    );
    assert!(error.abs() <= 1e-12 * dissolved, "{error}");
    let t = std::fs::read_to_string(straight.join("pellets.csv")).unwrap();
    let h = t.lines().next().unwrap();
    assert!(
        h.contains("gas_rate [mol/s]") && h.contains("reacted_fraction"),
        "{h}"
    );
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

fn bubble_scene(end: f64, extra: &str) -> String {
    format!(
        r#"name = "bubbles"
dimension = 2
[particles]
spacing = 0.01
[physics]
gravity = [0.0, -9.81]
[time]
end = {end}
cfl = 0.4
[output]
interval = 0.02
[output.snapshots]
width = 200
[bubbles]
temperature = 1773.0
foam_lifetime = 0.02
[[bubble_source]]
lo = [0.05, 0.045]
hi = [0.25, 0.06]
bubbles_per_second = 400.0
diameter = 0.012
diameter_log_sd = 0.2
[[material]]
name = "slag"
density = 2800.0
viscosity = 0.3
sound_speed = 10.0
cavitation_pressure = 0.0
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.3, 0.08]
[tank]
lo = [0.0, 0.0]
hi = [0.3, 0.15]
{extra}
"#
    )
}

/// Bubbles: born, risen, in the foam and burst within the run; the ledger
/// closes; a resumed run (random streams, contact clocks, lagged gas
/// fraction) is the straight run bit for bit; bubbles.csv, the VTU series
/// and the snapshots are written.
#[test]
fn bubble_runs_close_the_ledger_and_resume_bit_for_bit() {
    let (straight, split, a, b) =
        straight_and_resumed("bubbles", |end| bubble_scene(end, ""), 0.15, 0.3);
    assert!(
        particle_bits(&a) == particle_bits(&b),
        "resumed particle state differs"
    );
    assert_eq!(a.phases, b.phases, "resumed bubble state differs");
    let col = last_diagnostics(&straight);
    let (injected, held, vented) = (
        col("bubble_gas_injected"),
        col("bubble_gas_in_bubbles"),
        col("bubble_gas_vented"),
    );
    assert!(injected > 0.0 && vented > 0.0, "{injected} {vented}");
    assert!(
        (injected - held - vented).abs() <= 1e-12 * injected,
        "{injected} {held} {vented}"
    );
    // The population at each diagnostics time, every bubble at each frame.
    let population = last_row(&straight.join("bubbles.csv"));
    assert!(population("bursts") > 0.0, "no bubble burst");
    assert!(population("births") >= population("bursts"));
    let t = std::fs::read_to_string(straight.join("bubbles_members.csv")).unwrap();
    assert!(t.lines().next().unwrap().contains("diameter [m]"));
    assert!(straight.join("bubbles.pvd").exists());
    assert!(straight.join("snapshots/frame_00015.png").exists());
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

/// Fines in the bubble scene: the bubbles meet and carry some, let them go
/// as they burst, the counts add up, fines.pvd is written, and a resumed
/// run (the fines, their carriers and the draws' stream) is the straight
/// one bit for bit.
#[test]
fn floated_fines_ride_and_drop_and_resume_bit_for_bit() {
    let fines = "[bubbles.fines]\ndiameter = 0.002\ndensity = 4000.0\ncount = 3000\n\
                 lo = [0.02, 0.06]\nhi = [0.28, 0.08]\nattachment_probability = 1.0\n";
    let (straight, split, a, b) =
        straight_and_resumed("fines", |end| bubble_scene(end, fines), 0.15, 0.3);
    assert!(
        particle_bits(&a) == particle_bits(&b),
        "resumed particle state differs"
    );
    assert_eq!(a.phases, b.phases, "resumed bubble and fine state differs");
    let population = last_row(&straight.join("bubbles.csv"));
    let (met, stuck, dropped, riding) = (
        population("fine_encounters"),
        population("fine_attachments"),
        population("fine_releases"),
        population("fines_riding"),
    );
    assert!(stuck > 0.0 && dropped > 0.0, "{stuck} {dropped}");
    assert!(met >= stuck, "{met} {stuck}");
    assert_eq!(stuck - dropped, riding);
    let series = std::fs::read_to_string(straight.join("fines.pvd")).unwrap();
    assert!(series.matches("<DataSet").count() >= 15, "{series}");
    assert!(straight.join("fines_00001.vtu").exists());
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
    // With the flow off the drift closes the step: its encounters are
    // judged by the next one, across a checkpoint too.
    let still = |end| {
        bubble_scene(end, fines)
            .replacen("[physics]\n", "[physics]\nflow = false\n", 1)
            .replacen("cfl = 0.4\n", "dt_max = 2e-4\n", 1)
    };
    let (straight, split, a, b) = straight_and_resumed("fines_still", still, 0.15, 0.3);
    assert_eq!(
        a.phases, b.phases,
        "resumed bubble and fine state differs (flow off)"
    );
    assert!(last_row(&straight.join("bubbles.csv"))("fine_attachments") > 0.0);
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

/// Both gas models in one bath, the continuum's held gas handed to
/// bubbles: the two parts of the gas fraction, both ledgers and the ledger
/// across the forms close, and a resumed run is the straight one bit for
/// bit.
#[cfg(feature = "gas")]
#[test]
fn handed_over_gas_closes_every_ledger_and_resumes_bit_for_bit() {
    let scene = |end| {
        bubble_scene(
            end,
            "[gas]\nclosure = \"constant_slip\"\nrise_speed = 0.05\ntemperature = 1773.0\n\
             [[gas_source]]\nlo = [0.05, 0.01]\nhi = [0.25, 0.03]\nrate = 0.1\n\
             [bubbles.from_continuum]\ndiameter = 0.012\n",
        )
    };
    let (straight, split, a, b) = straight_and_resumed("handover", scene, 0.15, 0.3);
    assert!(
        particle_bits(&a) == particle_bits(&b),
        "resumed particle state differs"
    );
    assert_eq!(a.phases, b.phases, "resumed bubble state differs");
    assert_eq!(a.transports, b.transports, "resumed gas state differs");
    let p = &a.fluid.particles;
    use sph_fluid::fields::{GAS_EXCESS, GAS_FRACTION_BUBBLES, GAS_FRACTION_CONTINUUM};
    for part in [GAS_FRACTION_CONTINUUM, GAS_FRACTION_BUBBLES, GAS_EXCESS] {
        assert!(p.scalar(part).is_some(), "no {part}");
    }
    let col = last_diagnostics(&straight);
    let (given, taken, made) = (
        col("gas_to_bubbles"),
        col("bubble_gas_from_continuum"),
        col("gas_made"),
    );
    assert!(taken > 0.0, "no gas was handed over");
    assert!((given - taken).abs() <= 1e-12 * taken, "{given} {taken}");
    assert!(col("gas_overdrawn") == 0.0);
    for error in [
        "gas_ledger_error",
        "bubble_gas_ledger_error",
        "gas_all_forms_error",
    ] {
        assert!(col(error).abs() <= 1e-12 * made, "{error}: {}", col(error));
    }
    assert!(last_row(&straight.join("bubbles.csv"))("handovers") > 0.0);
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

/// A gassy block starts in balance: its liquid carries the mixture's
/// weight, (1 - eps0) rho0 g depth, and its first gas fraction is eps0, not
/// the gas's volume at the ambient pressure (which over-compressed the
/// liquid: 6.8 kPa at the floor of this bath against 1.1 kPa).
#[cfg(feature = "gas")]
#[test]
fn a_gassy_block_starts_at_the_mixtures_hydrostatic_pressure() {
    let eps0 = 0.29;
    let src = format!(
        "name = \"still_gas\"\ndimension = 2\n[particles]\nspacing = 0.004\n[physics]\ngravity = [0.0, -9.81]\n\
         [time]\nend = 0.1\n[gas]\ntemperature = 1773.0\n[[material]]\nname = \"slag\"\ndensity = 2800.0\n\
         viscosity = 0.5\nsound_speed = 20.0\n[[fluid_block]]\nmaterial = \"slag\"\nlo = [0.0, 0.0]\n\
         hi = [0.06, 0.06]\ngas_fraction = {eps0}\n[tank]\nlo = [0.0, 0.0]\nhi = [0.06, 0.12]\n"
    );
    let mut sim = pyro_driver::compiled::scheme::<2>(&load(&src)).unwrap();
    pyro_driver::compiled::initialise(&mut sim).unwrap();
    let p = &sim.fluid.particles;
    let eps = p
        .scalar(sph_fluid::fields::GAS_FRACTION)
        .expect("a gas fraction");
    let mut worst: f64 = 0.0;
    for a in (0..p.len()).filter(|&a| p.is_fluid(a)) {
        assert!(
            (eps[a] - eps0).abs() < 1e-9,
            "eps {} at {}",
            eps[a],
            p.position[a]
        );
        let head = (1.0 - eps0) * 2800.0 * 9.81 * (0.06 - p.position[a][1]);
        worst = worst.max((p.pressure[a] - head).abs());
    }
    // The EOS's round trip and eps = eps0 to round-off.
    assert!(
        worst < 1e-3,
        "pressure off the mixture's head by {worst} Pa"
    );
}

/// Every form the gas takes in one bath and every hand-over between them:
/// a reacting pellet splits its gas between the dissolved and the
/// continuum gas, a lance over-fills the continuum, whose held gas becomes
/// bubbles, the supersaturated bath nucleates bubbles on the pellet and
/// feeds them by mass transfer, and both the continuum and the bursting
/// bubbles vent. The ledger across the forms closes to round-off.
#[cfg(all(feature = "gas", feature = "pellets", feature = "bubbles"))]
#[test]
fn gas_in_all_four_forms_closes_the_ledger_across_them() {
    let scene = r#"name = "all_forms"
dimension = 2
[particles]
spacing = 0.005
smoothing_ratio = 2.0
[physics]
gravity = [0.0, -9.81]
[time]
end = 0.7
cfl = 0.4
[output]
interval = 0.05
diagnostics_interval = 0.01
[gas]
closure = "constant_slip"
rise_speed = 0.05
temperature = 1773.0
[[gas_source]]
lo = [0.0, 0.04]
hi = [0.1, 0.045]
rate = 0.02
[dissolved_gas]
temperature = 1773.0
[bubbles]
temperature = 1773.0
surface_tension = 0.45
mass_transfer = true
foam_lifetime = 0.02
lifetime_distribution = "fixed"
[bubbles.from_continuum]
diameter = 0.008
[bubbles.nucleation]
site_density = 100.0
cavity_radius = 1e-4
contact_angle = 90.0
on_walls = false
[reaction]
law = "first_order"
rate_constant = 0.01
reactant_density = 1.2e4
enthalpy = 0.0
gas_yield = 1.0
gas_molar_mass = 0.028
dissolved_fraction = 0.5
[[material]]
name = "slag"
density = 3000.0
viscosity = 0.5
sound_speed = 15.0
cavitation_pressure = 0.0
gas_diffusivity = 1e-5
solubility = { law = "henry", constant = 1e-5 }
[[material]]
name = "pellet"
density = 3000.0
sound_speed = 15.0
[[fluid_block]]
material = "slag"
lo = [0.0, 0.0]
hi = [0.1, 0.06]
gas_fraction = 0.1
dissolved_gas = 2.0
[tank]
lo = [0.0, 0.0]
hi = [0.1, 0.1]
[[pellet]]
material = "pellet"
shape = { kind = "ball", radius = 0.01 }
position = [0.05, 0.02]
"#;
    let out = temp("all_forms");
    run::run_scene(
        &load(scene),
        &RunOptions {
            out: out.clone(),
            progress: false,
            max_steps: None,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let col = last_diagnostics(&out);
    let made = col("gas_made");
    assert!(made > 0.0);
    let error = col("gas_all_forms_error");
    assert!(
        error.abs() <= 1e-12 * made,
        "all forms: {error} of {made} mol/m"
    );
    let bubbles = last_row(&out.join("bubbles.csv"));
    for (what, n) in [
        ("reaction gas", col("reaction_gas")),
        ("hand-overs", bubbles("handovers")),
        ("nucleations", bubbles("nucleations")),
        ("bursts", bubbles("bursts")),
        ("bubble gas absorbed", col("bubble_gas_absorbed")),
        ("continuum vented", col("gas_vented")),
        ("bubble gas vented", col("bubble_gas_vented")),
        ("dissolved", col("dissolved_gas [")),
        ("continuum", col("gas_in_bath")),
    ] {
        assert!(n > 0.0, "no {what}: {n}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Bubbles rising through a supersaturated bath take up its dissolved gas:
/// both ledgers close with the exchange, the gas in all its forms is kept,
/// and a resumed run is the straight one bit for bit.
#[cfg(feature = "gas")]
#[test]
fn growing_bubbles_close_both_ledgers_and_resume_bit_for_bit() {
    let scene = |end| {
        bubble_scene(end, "[dissolved_gas]\ntemperature = 1773.0\n")
            .replacen("foam_lifetime = 0.02\n", "foam_lifetime = 0.02\nmass_transfer = true\n", 1)
            .replacen(
                "cavitation_pressure = 0.0\n",
                "cavitation_pressure = 0.0\ngas_diffusivity = 1e-5\nsolubility = { law = \"henry\", constant = 1e-5 }\n",
                1,
            )
            .replacen("hi = [0.3, 0.08]\n", "hi = [0.3, 0.08]\ndissolved_gas = 20.0\n", 1)
    };
    let (straight, split, a, b) = straight_and_resumed("growing", scene, 0.1, 0.2);
    assert!(
        particle_bits(&a) == particle_bits(&b),
        "resumed particle state differs"
    );
    assert_eq!(a.phases, b.phases, "resumed bubble state differs");
    assert_eq!(
        a.transports, b.transports,
        "resumed dissolved state differs"
    );
    let col = last_diagnostics(&straight);
    let (injected, absorbed, held, vented) = (
        col("bubble_gas_injected"),
        col("bubble_gas_absorbed"),
        col("bubble_gas_in_bubbles"),
        col("bubble_gas_vented"),
    );
    assert!(absorbed > 0.1 * injected, "{absorbed} of {injected}");
    assert!(
        (injected + absorbed - held - vented).abs() <= 1e-12 * injected,
        "{injected} {absorbed} {held} {vented}"
    );
    let (dissolved, fed, error) = (
        col("dissolved_gas"),
        col("dissolved_fed"),
        col("dissolved_ledger_error"),
    );
    assert!(
        (fed + absorbed).abs() <= 1e-12 * absorbed,
        "{fed} {absorbed}"
    );
    assert!(error.abs() <= 1e-12 * dissolved, "{error}");
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&split);
}

#[test]
fn bubble_scene_errors_name_the_key_and_line() {
    let bad = |extra: &str| {
        LoadedScene::from_str(&bubble_scene(0.1, extra), Path::new("b.toml"))
            .unwrap_err()
            .to_string()
    };
    // Beside the continuum gas: one gas, at one pressure above the bath.
    let e = bad("[gas]\ntemperature = 1773.0\nambient_pressure = 2e5\n");
    assert!(
        e.contains("bubbles.ambient_pressure") && e.contains("b.toml:"),
        "{e}"
    );
    let e = bad("[physics.shifting]\n");
    assert!(e.contains("shifting"), "{e}");
    let swap = |from: &str, to: &str| {
        LoadedScene::from_str(
            &bubble_scene(0.1, "").replace(from, to),
            Path::new("b.toml"),
        )
        .unwrap_err()
        .to_string()
    };
    let e = swap("foam_lifetime = 0.02", "foam_lifetime = -1.0");
    assert!(e.contains("bubbles.foam_lifetime"), "{e}");
    let e = swap("diameter = 0.012", "diameter = 0.0");
    assert!(e.contains("bubble_source[0].diameter"), "{e}");
    let e = swap(
        "bubbles_per_second = 400.0",
        "bubbles_per_second = 400.0\nmoles_per_second = 1.0",
    );
    assert!(e.contains("bubble_source[0].bubbles_per_second"), "{e}");
    let e = swap("temperature = 1773.0", "temprature = 1773.0");
    assert!(e.contains("temprature"), "{e}");
    let fines = |extra: &str| {
        bad(&format!(
            "[bubbles.fines]\ndiameter = 1e-4\ndensity = 4000.0\ncount = 10\n\
             lo = [0.0, 0.0]\nhi = [0.1, 0.1]\n{extra}"
        ))
    };
    let e = fines("attachment_probability = 1.5\n");
    assert!(
        e.contains("bubbles.fines.attachment_probability") && e.contains("b.toml:"),
        "{e}"
    );
    let e = fines("attachment_probability = 0.5\nsize = 2\n");
    assert!(e.contains("size"), "{e}");
    let e = fines("").to_string();
    assert!(e.contains("attachment_probability"), "{e}");
}

#[test]
fn gas_scene_errors_name_the_key_and_line() {
    let bad = |extra: &str| {
        LoadedScene::from_str(&pellet_scene(0.1, extra), Path::new("g.toml"))
            .unwrap_err()
            .to_string()
    };
    let e = bad("[[gas_source]]\nlo = [0.0, 0.0]\nhi = [0.1, 0.1]\nrate = 1.0\n");
    assert!(
        e.contains("gas_source") && e.contains("[gas]") && e.contains("g.toml:"),
        "{e}"
    );
    let e = bad("[gas]\nmax_fraction = 1.5\n");
    assert!(
        e.contains("gas.max_fraction") && e.contains("between 0 and 1"),
        "{e}"
    );
    let e = bad("[gas]\nbubbles = true\n");
    assert!(e.contains("bubbles"), "{e}");
    let e = bad("[gas]\n[reaction]\nlaw = \"first_order\"\nreactant_density = 1e4\n");
    assert!(e.contains("reaction.rate_constant"), "{e}");
    let e = bad("[gas]\n[reaction]\nlaw = \"arrhenius\"\npre_exponential = 1.0\n");
    assert!(e.contains("activation_energy"), "{e}");
}

/// `pyro resume --end` must be a finite time past the checkpoint's: NaN,
/// infinity or an earlier time would run forever or do nothing.
#[test]
fn resume_end_is_validated() {
    let dir = temp("resume_end");
    let opts = RunOptions {
        out: dir.clone(),
        progress: false,
        max_steps: None,
    };
    run::run_scene(&load(&scene(0.02)), &opts).unwrap();
    for end in [f64::NAN, f64::INFINITY, -1.0, 0.01] {
        let e = run::resume(&dir, false, Some(end)).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{end}: {e}");
        assert!(e.to_string().contains("--end"), "{e}");
    }
    run::resume(&dir, false, Some(0.03)).unwrap();
}

/// A conduction limit far below the step (the poorest heat capacity and the
/// best conductivity a scene may give) no longer sub-cycles without end:
/// the step shrinks to 200 limits and the run stops at the floor (raised
/// to 1e-6 s here, so the stop comes at once), naming the heat model.
#[test]
fn stiff_conduction_stops_at_the_floor_naming_the_model() {
    let src = r#"name = "stiff_heat"
dimension = 2
[domain]
lo = [0.0, 0.0]
hi = [0.1, 0.08]
periodic = [false, true]
[particles]
spacing = 0.01
[physics]
flow = false
[heat]
[time]
end = 1.0
dt_max = 0.1
dt_min = 1.0e-6
[[material]]
name = "m"
density = 1000.0
sound_speed = 10.0
conductivity = 1.0e5
heat_capacity = 1.0e-3
[[fluid_block]]
material = "m"
lo = [0.0, 0.0]
hi = [0.1, 0.08]
temperature = 300.0
"#;
    let loaded = LoadedScene::from_str(src, Path::new("stiff.toml")).unwrap();
    let dir = temp("stiff_heat");
    let opts = RunOptions {
        out: dir,
        progress: false,
        max_steps: None,
    };
    let started = std::time::Instant::now();
    let e = run::run_scene(&loaded, &opts).unwrap_err();
    assert!(started.elapsed().as_secs() < 30, "it must stop, not spin");
    assert_eq!(e.exit_code(), 1);
    assert!(e.to_string().contains("`enthalpy` model"), "{e}");
}

/// `pyro run --max-steps N` stops after N steps with the outputs and the
/// checkpoint of an end, and the run resumes from there.
#[test]
fn max_steps_stops_early_and_resumes() {
    let dir = temp("max_steps");
    let opts = RunOptions {
        out: dir.clone(),
        progress: false,
        max_steps: Some(5),
    };
    let s = run::run_scene(&load(&scene(0.05)), &opts).unwrap();
    assert_eq!(s.steps, 5);
    assert!(s.end_time < 0.05);
    assert!(dir.join("checkpoint.bin").exists());
    let done = run::resume(&dir, false, None).unwrap();
    assert!(done.end_time >= 0.05 - 1e-12 && done.steps > 5);
}

/// A sound speed too low for the flow: the run warns, in its log and in
/// run.json, that it is no longer weakly compressible.
#[test]
fn low_sound_speed_warns_in_run_json() {
    let dir = temp("mach");
    let src = scene(0.15).replace("sound_speed = 30.0", "sound_speed = 4.0");
    let opts = RunOptions {
        out: dir.clone(),
        progress: false,
        max_steps: None,
    };
    // It may also stop on its density: the warning is written either way.
    let _ = run::run_scene(&load(&src), &opts);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let w = json["warnings"][0].as_str().unwrap_or_default();
    assert!(w.contains("Mach") && w.contains("particle"), "{json}");
    // The default water dam break stays below Mach 0.3: no warning.
    let calm = temp("mach_calm");
    let opts = RunOptions {
        out: calm.clone(),
        progress: false,
        max_steps: None,
    };
    run::run_scene(&load(&scene(0.1)), &opts).unwrap();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(calm.join("run.json")).unwrap()).unwrap();
    assert_eq!(json["warnings"].as_array().map(|a| a.len()), Some(0));
}

/// A mesh pellet scaled far past the bath is refused from its bounding box
/// before it is sampled (the paper's 3D scene with one octahedron at scale 3
/// instead of 0.016: 1.7e9 lattice sites; `pyro check` ran for minutes and
/// then out of memory).
#[test]
fn a_huge_mesh_pellet_is_refused_before_sampling() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let text = std::fs::read_to_string(dir.join("paper_gas_continuum_3d.toml")).unwrap();
    let huge = text.replacen("scale = 0.016", "scale = 3", 1);
    assert_ne!(huge, text);
    let loaded = LoadedScene::from_str(&huge, &dir.join("huge_mesh.toml")).unwrap();
    let e = assemble::summary(&loaded).unwrap_err().to_string();
    assert!(
        e.contains(".shape.scale") && e.contains("lattice sites"),
        "{e}"
    );
}
