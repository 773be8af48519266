//! Builds a grasp in code (no TOML) and solves it: three soft fingers 120° apart on a sphere
//! of radius 5 cm holding a 0.2 kg object against gravity, elliptic friction model.
//!
//! Run: `cargo run --release --example three_fingers`
use grasp_model::{Contact, FrictionModel, Grasp, GraspOutcome};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let r = 0.05;
    let contacts = (0..3).map(|k| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
        let p = [r * a.cos(), r * a.sin(), 0.0];
        let inward = [-a.cos(), -a.sin(), 0.0]; // the normal points into the object
        Contact::new(p, inward, 0.5)
            .with_torsion(0.05)
            .named(format!("finger {}", k + 1))
    });
    let grasp = Grasp::builder(FrictionModel::SoftElliptic)
        .name("three soft fingers on a sphere")
        .wrench([0.0, 0.0, -0.2 * 9.81, 0.0, 0.0, 0.0])
        .contacts(contacts)
        .build()?;
    match grasp_model::solve(&grasp, &ipm::Settings::default())? {
        GraspOutcome::Optimal(sol) => {
            for (c, f) in grasp.contacts.iter().zip(&sol.forces) {
                println!(
                    "{:>9}: normal {:.6}, tangents ({:.6}, {:.6}), torsion {:.6}",
                    c.name, f[0], f[1], f[2], f[3]
                );
            }
            println!(
                "p* = {:.10} after {} iterations",
                sol.objective, sol.iterations
            );
            println!(
                "residuals: equilibrium {:.1e}, friction {:.1e}, gap {:.1e}",
                sol.residuals.equilibrium, sol.residuals.friction, sol.residuals.gap
            );
        }
        GraspOutcome::Infeasible(inf) => println!("infeasible: {}", inf.description),
    }
    Ok(())
}
