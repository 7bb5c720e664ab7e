//! Each command: load, call the libraries, emit.

use crate::Failure;
use crate::args::{AssemblyArg, CatalogAction, Cli, Command, Global, JointArgs};
use crate::output::*;
use anyhow::{Context, anyhow};
use mrr_assembly::{Assembly, Enumeration};
use mrr_catalog::{Catalog, Role};
use mrr_kinematics::{DhTable, Model, Pose};
use nalgebra::Matrix6xX;
use std::collections::BTreeMap;

pub fn run(cli: Cli) -> Result<(), Failure> {
    let catalog = load_catalog(&cli.global)?;
    let g = &cli.global;
    match cli.command {
        Command::Catalog {
            action: CatalogAction::Validate,
        } => validate(g, &catalog),
        Command::Catalog {
            action: CatalogAction::List,
        } => list(g, &catalog),
        Command::Enumerate { layout } => enumerate(g, &catalog, &layout),
        Command::Screen { opts, sub } => crate::screen::run(g, &catalog, &opts, sub.as_ref()),
        Command::Dh { assembly, modified } => dh(g, &catalog, &assembly, modified),
        Command::Fk { assembly, q } => fk(g, &catalog, &assembly, &q),
        Command::Jacobian { assembly, q } => jacobian(g, &catalog, &assembly, &q),
        Command::Urdf { assembly, output } => urdf(&catalog, &assembly, output.as_deref()),
        Command::Bus {
            action:
                crate::args::BusAction::Serve {
                    listen,
                    bitrate,
                    allow_remote,
                    duration,
                },
        } => bus_serve(listen, bitrate, allow_remote, duration),
        Command::Experiment {
            action:
                crate::args::ExperimentAction::Thesis {
                    rate,
                    trials,
                    seed,
                    sweep,
                    report,
                    delta_f,
                },
        } => crate::experiment::thesis(
            g,
            &catalog,
            (rate, &sweep, delta_f),
            trials,
            seed,
            report.as_deref(),
        ),
        Command::Demo {
            assembly,
            rate,
            duration,
            bitrate,
            seed,
            watchdog,
            fault_reset,
            fault,
            law,
            delta_f,
        } => crate::demo::run(
            g,
            &catalog,
            &assembly,
            rate,
            duration,
            bitrate,
            seed,
            (watchdog, fault_reset),
            &fault,
            (law, delta_f),
        ),
        Command::Drive {
            action:
                crate::args::DriveAction::Emulate {
                    bus,
                    assembly,
                    nodes,
                    duration,
                    seed,
                    watchdog,
                },
        } => crate::realtime::emulate(
            g,
            &catalog,
            &bus,
            mrr_rig::realtime::EmulateConfig {
                assembly,
                nodes,
                duration,
                seed,
                watchdog_cycles: watchdog,
            },
        ),
        Command::Control {
            action:
                crate::args::ControlAction::Run {
                    bus,
                    bounds,
                    rate,
                    duration,
                    trajectory,
                    watchdog,
                    heartbeat_timeout,
                    fault_reset,
                    sdo_timeout,
                    law,
                    delta_f,
                },
        } => crate::realtime::control(
            g,
            &bus,
            &bounds,
            crate::realtime::ControlOpts {
                rate,
                duration,
                trajectory,
                watchdog,
                heartbeat_timeout,
                fault_reset,
                sdo_timeout,
                law,
                delta_f,
            },
        ),
        Command::Drive {
            action:
                crate::args::DriveAction::Eds {
                    node,
                    joint,
                    output,
                },
        } => drive_eds(&catalog, node, &joint, output.as_deref()),
        Command::Dynamics {
            assembly,
            q,
            qd,
            qdd,
            deg,
            ignore_limits,
            payload,
        } => crate::dyncmd::dynamics(
            g,
            &catalog,
            &assembly,
            &q,
            qd.as_deref(),
            qdd.as_deref(),
            deg,
            ignore_limits,
            payload,
        ),
        Command::Simulate {
            assembly,
            duration,
            rate,
            q0,
            torque,
            sine,
            hold,
            payload,
            seed,
            output,
            svg,
            sample,
        } => {
            let args = crate::dyncmd::SimArgs {
                duration,
                rate,
                q0: q0.as_deref(),
                torque: torque.as_deref(),
                sine,
                hold,
                payload,
                seed,
                output: output.as_deref(),
                svg: svg.as_deref(),
                sample,
            };
            crate::dyncmd::simulate(g, &catalog, &assembly, &args)
        }
        Command::Calibrate { action } => crate::dyncmd::calibrate(g, &catalog, &action),
        Command::Bounds {
            assembly,
            payload,
            trajectory,
            kp,
            samples,
        } => crate::dyncmd::bounds(g, &catalog, &assembly, payload, &trajectory, kp, samples),
    }
}

fn load_catalog(g: &Global) -> Result<Catalog, Failure> {
    match &g.catalog {
        Some(path) => Ok(mrr_catalog::load_path(path)?),
        None => mrr_catalog::embedded()
            .map_err(|e| Failure::Internal(anyhow!(e).context("the embedded catalog is invalid"))),
    }
}

fn validate(g: &Global, cat: &Catalog) -> Result<(), Failure> {
    let errors = mrr_assembly::validate_catalog(cat);
    if !errors.is_empty() {
        let text: Vec<String> = errors.iter().map(ToString::to_string).collect();
        return Err(Failure::Input(anyhow!("{}", text.join("\n"))));
    }
    emit(
        g.format,
        &ValidateDoc {
            valid: true,
            modules: cat.modules.len(),
            layouts: cat.layouts.len(),
            assemblies: cat.assemblies.len(),
            tasks: cat.tasks.len(),
        },
    )
}

fn role(r: Role) -> &'static str {
    match r {
        Role::Joint => "joint",
        Role::Tube => "tube",
        Role::Base => "base",
        Role::Tool => "tool",
    }
}

fn list(g: &Global, cat: &Catalog) -> Result<(), Failure> {
    let modules = cat
        .modules
        .values()
        .map(|m| ModuleEntry {
            name: m.name.clone(),
            family: m.family.clone(),
            role: role(m.role),
            mass_kg: m.mass,
            ports: m.ports.iter().map(|p| p.name.clone()).collect(),
            description: m.description.clone(),
        })
        .collect();
    let mut layouts = Vec::new();
    for l in cat.layouts.values() {
        let count = Enumeration::new(cat, &l.name)?.len();
        layouts.push(LayoutEntry {
            name: l.name.clone(),
            modules: l.elements.iter().map(|e| e.module.clone()).collect(),
            port_assemblies: count,
            description: l.description.clone(),
        });
    }
    let mut assemblies = Vec::new();
    for a in cat.assemblies.values() {
        let asm = mrr_assembly::from_def(cat, a)?;
        assemblies.push(AssemblyEntry {
            name: a.name.clone(),
            id: asm.id,
            description: a.description.clone(),
        });
    }
    let tasks = cat
        .tasks
        .values()
        .map(|t| TaskEntry {
            name: t.name.clone(),
            points: t.points.len(),
            description: t.description.clone(),
        })
        .collect();
    emit(
        g.format,
        &CatalogDoc {
            modules,
            layouts,
            assemblies,
            tasks,
        },
    )
}

fn joint_ports(asm: &Assembly<'_>) -> Vec<JointPorts> {
    asm.joints()
        .into_iter()
        .zip(asm.joint_ports())
        .map(|((node, _), (input, output))| JointPorts {
            joint: node.name.clone(),
            module: node.module.name.clone(),
            input,
            output: output.unwrap_or_default(),
        })
        .collect()
}

fn enumerate(g: &Global, cat: &Catalog, layout: &str) -> Result<(), Failure> {
    let e = Enumeration::new(cat, layout)?;
    let mut assemblies = Vec::with_capacity(e.len() as usize);
    for (index, asm) in (0..e.len()).zip(e.iter()) {
        let asm = asm?;
        assemblies.push(EnumeratedAssembly {
            id: asm.id.clone(),
            index,
            ports: joint_ports(&asm),
            joint_kinds: asm.joint_kinds().iter().map(|k| k.as_str()).collect(),
        });
    }
    emit(
        g.format,
        &EnumerateDoc {
            layout: layout.to_owned(),
            count: e.len(),
            assemblies,
        },
    )
}

pub fn model<'c>(cat: &'c Catalog, a: &AssemblyArg) -> Result<(Assembly<'c>, Model), Failure> {
    let asm = mrr_assembly::resolve(cat, &a.assembly)?;
    let model = Model::new(&asm)?;
    Ok((asm, model))
}

fn dh(g: &Global, cat: &Catalog, a: &AssemblyArg, modified: bool) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let mut table = DhTable::standard(&model);
    if modified {
        table = table.to_modified();
    }
    emit(
        g.format,
        &DhDoc {
            assembly: asm.id,
            convention: table.convention.as_str(),
            rows: table
                .rows
                .iter()
                .map(|r| DhRowDoc {
                    a: snap(r.a),
                    alpha: snap(r.alpha),
                    d: snap(r.d),
                    theta_offset: snap(r.theta_offset),
                })
                .collect(),
            base: rows(&table.base),
            tool: rows(&table.tool),
        },
    )
}

/// A comma-separated list of `n` finite numbers, degrees converted when `deg`.
pub fn parse_list(name: &str, text: &str, n: usize, deg: bool) -> Result<Vec<f64>, Failure> {
    let mut v = Vec::new();
    for (i, s) in text.split(',').enumerate() {
        let x: f64 = s
            .trim()
            .parse()
            .with_context(|| format!("{name}: value {} (`{s}`) is not a number", i + 1))?;
        if !x.is_finite() {
            return Err(anyhow!("{name}: value {} is not finite", i + 1).into());
        }
        v.push(if deg { x.to_radians() } else { x });
    }
    if v.len() != n {
        return Err(anyhow!(
            "{name}: {} values given, the assembly has {n} joints",
            v.len()
        )
        .into());
    }
    Ok(v)
}

/// Refuse joint angles outside the joint ranges.
pub fn check_limits(model: &Model, q: &[f64]) -> Result<(), Failure> {
    for (v, joint) in q.iter().zip(&model.joints) {
        if *v < joint.lower - 1e-12 || *v > joint.upper + 1e-12 {
            return Err(anyhow!(
                "joint {} = {:.6} rad is outside its range [{:.6}, {:.6}] rad ({} joint); pass --ignore-limits to accept",
                joint.name,
                v,
                joint.lower,
                joint.upper,
                joint.kind.as_str()
            )
            .into());
        }
    }
    Ok(())
}

/// Parse and check `--q`: one finite value per joint, within its range
/// unless `--ignore-limits`.
fn joint_values(model: &Model, j: &JointArgs) -> Result<Vec<f64>, Failure> {
    let q = parse_list("--q", &j.q, model.dof(), j.deg)?;
    if !j.ignore_limits {
        check_limits(model, &q)?;
    }
    Ok(q)
}

fn fk(g: &Global, cat: &Catalog, a: &AssemblyArg, j: &JointArgs) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let q = joint_values(&model, j)?;
    let mut frames = vec![Pose::IDENTITY; model.dof()];
    let mut poses = vec![Pose::IDENTITY; model.parts.len()];
    model.part_poses(&q, &mut frames, &mut poses);
    let links: BTreeMap<String, Matrix4> = model
        .parts
        .iter()
        .zip(&poses)
        .map(|(p, t)| (p.name.clone(), rows(t)))
        .collect();
    let tool = model.tool_pose(&q);
    emit(
        g.format,
        &FkDoc {
            assembly: asm.id,
            q,
            tool: rows(&tool),
            tool_link: "tcp".into(),
            links,
        },
    )
}

fn jacobian(g: &Global, cat: &Catalog, a: &AssemblyArg, j: &JointArgs) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let q = joint_values(&model, j)?;
    let mut jac = Matrix6xX::zeros(model.dof());
    model.jacobian(&q, &mut jac);
    let rows = (0..6)
        .map(|r| (0..model.dof()).map(|c| snap(jac[(r, c)])).collect())
        .collect();
    emit(
        g.format,
        &JacobianDoc {
            assembly: asm.id,
            q,
            jacobian: rows,
        },
    )
}

fn urdf(cat: &Catalog, a: &AssemblyArg, output: Option<&std::path::Path>) -> Result<(), Failure> {
    let (asm, model) = model(cat, a)?;
    let name = asm.name.clone().unwrap_or_else(|| asm.id.clone());
    let xml = mrr_urdf::to_string(&model, &name).map_err(|e| Failure::Internal(e.into()))?;
    match output {
        Some(path) => std::fs::write(path, xml)
            .with_context(|| format!("cannot write `{}`", path.display()))?,
        None => crate::output::stdout(&xml)?,
    }
    Ok(())
}

fn drive_eds(
    cat: &Catalog,
    node: u8,
    joint: &str,
    output: Option<&std::path::Path>,
) -> Result<(), Failure> {
    if !(1..=127).contains(&node) {
        return Err(anyhow!("--node: {node} is not in 1..=127").into());
    }
    let m = cat
        .module(joint)
        .ok_or_else(|| anyhow!("--joint: no module `{joint}` in the catalog"))?;
    let spec = m
        .joint
        .as_ref()
        .ok_or_else(|| anyhow!("--joint: `{joint}` is not a joint module"))?;
    let rated_mnm = (spec.motor.rated_torque * 1000.0).round() as u32;
    let od = mrr_canopen::od::drive_dictionary(node, rated_mnm);
    let eds = od.eds(&format!("mrr emulated CiA 402 drive for `{joint}`"), "mrr");
    match output {
        Some(path) => std::fs::write(path, eds)
            .with_context(|| format!("cannot write `{}`", path.display()))?,
        None => crate::output::stdout(&eds)?,
    }
    Ok(())
}

fn bus_serve(
    listen: std::net::SocketAddr,
    bitrate: f64,
    allow_remote: bool,
    duration: Option<f64>,
) -> Result<(), Failure> {
    use mrr_canopen::socketcand;
    if !(bitrate.is_finite() && bitrate > 0.0) {
        return Err(anyhow!("--bitrate must be positive").into());
    }
    let listener = socketcand::bind(listen, allow_remote)?;
    let addr = listener
        .local_addr()
        .map_err(|e| Failure::Internal(e.into()))?;
    crate::output::stdout(&format!("listening on {addr}\n"))?;
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    if let Some(d) = duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(anyhow!("--duration must be positive").into());
        }
        let s = std::sync::Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_secs_f64(d));
            s.store(true, std::sync::atomic::Ordering::Relaxed);
        });
    }
    socketcand::serve(
        listener,
        socketcand::ServeOptions {
            bitrate,
            allow_remote,
        },
        stop,
    )
    .map_err(|e| Failure::Internal(e.into()))
}
