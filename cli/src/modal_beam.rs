//! `flexloop modal beam`: modal data of a clamped beam, written to a file.

use clap::{Args, ValueEnum};
use flexloop_model::modal::{BeamSpec, Direction, MassModelKind, Section};
use flexloop_model::{Node, is_identifier};
use nalgebra::Vector3;
use std::path::PathBuf;

#[derive(Args)]
pub struct BeamArgs {
    /// Beam length (m).
    #[arg(long, value_parser = positive)]
    length: f64,
    /// Number of finite elements.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u16).range(1..=200))]
    elements: u16,
    /// Number of modes kept (the lowest).
    #[arg(long)]
    modes: usize,
    /// Body axis the beam runs along from the origin.
    #[arg(long, value_enum, default_value_t = Axis::PlusX, allow_hyphen_values = true)]
    direction: Axis,
    #[arg(long, value_enum, default_value_t = Mass::Consistent)]
    mass_model: Mass,
    /// Density ρ (kg/m³).
    #[arg(long, value_parser = positive)]
    density: f64,
    /// Young's modulus E (Pa).
    #[arg(long, value_parser = positive)]
    youngs_modulus: f64,
    /// Shear modulus G (Pa).
    #[arg(long, value_parser = positive)]
    shear_modulus: f64,
    /// Section shape; give its dimensions with the matching options.
    #[arg(long, value_enum)]
    section: Shape,
    #[arg(long, value_parser = positive, required_if_eq("section", "circle"))]
    diameter: Option<f64>,
    #[arg(long, value_parser = positive, required_if_eq("section", "tube"))]
    outer_diameter: Option<f64>,
    #[arg(long, value_parser = positive, required_if_eq("section", "tube"))]
    wall_thickness: Option<f64>,
    /// Along local y (see the direction table in mechanisms/README.md).
    #[arg(long, value_parser = positive, required_if_eq("section", "rectangle"))]
    width: Option<f64>,
    /// Along local z.
    #[arg(long, value_parser = positive, required_if_eq("section", "rectangle"))]
    height: Option<f64>,
    #[arg(long, value_parser = positive, required_if_eq("section", "general"))]
    area: Option<f64>,
    #[arg(long, value_parser = positive, required_if_eq("section", "general"))]
    iyy: Option<f64>,
    #[arg(long, value_parser = positive, required_if_eq("section", "general"))]
    izz: Option<f64>,
    #[arg(long, value_parser = positive, required_if_eq("section", "general"))]
    torsion_constant: Option<f64>,
    /// Modal damping ratio ζ of every mode.
    #[arg(long, default_value_t = 0.0)]
    damping_ratio: f64,
    /// Append the static correction of the root's six rigid-body
    /// accelerations to the modes (see mechanisms/README.md).
    #[arg(long)]
    static_correction: bool,
    /// A named node, `name=x,y,z` in body axes (repeatable).
    #[arg(long = "node", value_parser = node)]
    nodes: Vec<(String, Vector3<f64>)>,
    /// Output file.
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(Clone, Copy, ValueEnum)]
enum Axis {
    #[value(name = "+x")]
    PlusX,
    #[value(name = "-x")]
    MinusX,
    #[value(name = "+y")]
    PlusY,
    #[value(name = "-y")]
    MinusY,
    #[value(name = "+z")]
    PlusZ,
    #[value(name = "-z")]
    MinusZ,
}

#[derive(Clone, Copy, ValueEnum)]
enum Mass {
    Consistent,
    Lumped,
}

#[derive(Clone, Copy, ValueEnum)]
enum Shape {
    Circle,
    Tube,
    Rectangle,
    General,
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(format!("`{s}` is not a positive number")),
    }
}

fn node(s: &str) -> Result<(String, Vector3<f64>), String> {
    let (name, pos) = s.split_once('=').ok_or("write a node as name=x,y,z")?;
    if !is_identifier(name) || name == "origin" {
        return Err(format!(
            "`{name}` is not a usable node name (an identifier other than `origin`)"
        ));
    }
    let v: Vec<f64> = pos
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok((name.to_string(), Vector3::new(x, y, z))),
        _ => Err(format!("node `{name}` needs three finite coordinates x,y,z")),
    }
}

impl BeamArgs {
    fn spec(&self) -> Result<BeamSpec, String> {
        let section = match self.section {
            Shape::Circle => Section::circle(self.diameter.unwrap_or_default()),
            Shape::Tube => {
                let (d, t) = (
                    self.outer_diameter.unwrap_or_default(),
                    self.wall_thickness.unwrap_or_default(),
                );
                if 2.0 * t >= d {
                    return Err(format!(
                        "--wall-thickness {t} is not below half of --outer-diameter {d}; use --section circle"
                    ));
                }
                Section::tube(d, t)
            }
            Shape::Rectangle => {
                Section::rectangle(self.width.unwrap_or_default(), self.height.unwrap_or_default())
            }
            Shape::General => Section {
                area: self.area.unwrap_or_default(),
                iyy: self.iyy.unwrap_or_default(),
                izz: self.izz.unwrap_or_default(),
                torsion_constant: self.torsion_constant.unwrap_or_default(),
            },
        };
        let elements = usize::from(self.elements);
        if self.modes > 6 * elements {
            return Err(format!(
                "--modes {} exceeds the {} dofs of {elements} elements",
                self.modes,
                6 * elements
            ));
        }
        if !(self.damping_ratio.is_finite() && self.damping_ratio >= 0.0) {
            return Err("--damping-ratio must be a non-negative number".into());
        }
        Ok(BeamSpec {
            length: self.length,
            direction: match self.direction {
                Axis::PlusX => Direction::PlusX,
                Axis::MinusX => Direction::MinusX,
                Axis::PlusY => Direction::PlusY,
                Axis::MinusY => Direction::MinusY,
                Axis::PlusZ => Direction::PlusZ,
                Axis::MinusZ => Direction::MinusZ,
            },
            elements,
            modes: self.modes,
            mass_model: match self.mass_model {
                Mass::Consistent => MassModelKind::Consistent,
                Mass::Lumped => MassModelKind::Lumped,
            },
            density: self.density,
            youngs_modulus: self.youngs_modulus,
            shear_modulus: self.shear_modulus,
            section,
            damping_ratio: self.damping_ratio,
            static_correction: self.static_correction,
        })
    }
}

pub fn run(args: &BeamArgs) -> crate::Outcome {
    let error = |e: String| format!("error: {e}");
    let spec = args.spec().map_err(error)?;
    let modes = spec.solve().map_err(|e| error(e.to_string()))?;
    let mut nodes = vec![Node::origin(spec.modes)];
    for (name, position) in &args.nodes {
        let (phi, psi) = modes.node_shapes(position).map_err(|e| {
            error(format!(
                "node `{name}` lies beyond the beam tip (station {} m > length {} m)",
                e.station, spec.length
            ))
        })?;
        nodes.push(Node {
            name: name.clone(),
            position: *position,
            phi,
            psi,
            shortening: Some(flexloop_model::modal::NodeShortening {
                axis: modes.axis(),
                slopes: modes.slopes_to(position),
            }),
        });
    }
    let command: Vec<String> = std::iter::once("flexloop".to_string())
        .chain(std::env::args().skip(1))
        .collect();
    let header = format!(
        "flexloop modal data of a clamped beam ({} modes{})\ngenerated by: {}\n\
         read it with `modal_file = \"...\"` in a [[body]] of a mechanism file",
        spec.modes,
        match modes.count() - spec.modes {
            0 => String::new(),
            c => format!(" + {c} static corrections"),
        },
        command.join(" ")
    );
    let text = flexloop_model::modal::to_toml(&header, &modes.mass_properties(), &modes.modal_data(), &nodes);
    crate::output::write_atomic(&args.output, text.as_bytes())?;
    let p = modes.mass_properties();
    let mut out = format!(
        "beam: mass {:.6} kg, center of mass {:?} m\n{:>4}  {:>14}  mode\n",
        p.mass,
        p.center_of_mass.as_slice(),
        "",
        "frequency (Hz)"
    );
    for (k, (w, label)) in modes.frequencies.iter().zip(&modes.labels).enumerate() {
        out.push_str(&format!(
            "{:>4}  {:>14.6}  {label}\n",
            k + 1,
            w / std::f64::consts::TAU
        ));
    }
    out.push_str(&format!("wrote {}\n", args.output.display()));
    crate::output::print(&out)
}
