//! Solver settings, with documented defaults and validation.

/// Which path-following variant to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Variant {
    /// Mehrotra predictor-corrector: an affine-scaling predictor of step `α_aff`,
    /// `σ = (1 − α_aff)³` (in the embedding this is Mehrotra's `(μ_aff/μ)³`), and a corrector
    /// with the second-order term. The default.
    Mehrotra,
    /// The thesis' basic method (Antoniou & Lu, Algorithm 14.1): one Newton direction per
    /// iteration towards the target `σ μ` with a fixed `σ`, step `min(1, γ α̂)`.
    Basic {
        /// Fixed centring parameter, `0 ≤ σ < 1`.
        sigma: f64,
    },
}

/// Solver settings. `Settings::default()` gives the documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Relative duality-gap tolerance: stop when `|p − d| ≤ tol_gap_abs + tol_gap_rel·min(|p|,|d|)`
    /// (default 1e-9).
    pub tol_gap_rel: f64,
    /// Absolute duality-gap tolerance (default 1e-9).
    pub tol_gap_abs: f64,
    /// Relative primal and dual residual tolerance (default 1e-9).
    pub tol_feas: f64,
    /// Tolerance on the normalised infeasibility certificates (default 1e-8, as Clarabel):
    /// with `‖A'z‖∞ ≤ tol · (−b'z)`, `z'(b − A x) < 0` for every `x` with `‖x‖₁ < 1/tol`, so
    /// no such `x` is feasible.
    pub tol_infeas: f64,
    /// Iteration limit (default 200).
    pub max_iter: usize,
    /// Predictor-corrector or the thesis' basic method (default Mehrotra).
    pub variant: Variant,
    /// Fraction `γ` of the largest feasible step taken, `0 < γ < 1` (default 0.99). On an
    /// LP (every cone block an orthant) Mehrotra's method takes at least `1 − σ`, at most
    /// `1 − 10⁻⁵` (docs/ipm.md §5).
    pub gamma: f64,
    /// Static regularisation `δ` added to the equilibrated reduced KKT system (`+δ` on the
    /// Schur complement, `−δ` on equality rows; default 1e-13). The Schur complement is a
    /// normal-equations matrix, so its small eigenvalues are small indeed: a larger `δ` costs
    /// accuracy that refinement has to win back.
    pub static_reg: f64,
    /// Iterative-refinement steps against the full KKT system on each solve near the end
    /// (default 10; stops early when the residual stops halving, and takes back a
    /// correction that made it larger).
    pub refine_steps: usize,
    /// Reduced tolerance: a run that stalls or hits the iteration limit at a point whose
    /// residuals and relative gap are all below this is reported `AlmostOptimal` (default 1e-6).
    pub tol_reduced: f64,
    /// How the Newton system's saddle matrix is factored (default: structured when the cones
    /// split the variables into groups, as in the full-space grasp problem, and the system is
    /// not tiny; dense otherwise; docs/ipm.md §4).
    pub kkt: crate::KktMethod,
    /// Print a per-iteration table to stderr (default false).
    pub verbose: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tol_gap_rel: 1e-9,
            tol_gap_abs: 1e-9,
            tol_feas: 1e-9,
            tol_infeas: 1e-8,
            max_iter: 200,
            variant: Variant::Mehrotra,
            gamma: 0.99,
            static_reg: 1e-13,
            refine_steps: 10,
            tol_reduced: 1e-6,
            kkt: crate::KktMethod::Auto,
            verbose: false,
        }
    }
}

/// A setting outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid setting {name} = {value}: {allowed}")]
pub struct SettingsError {
    /// The setting's field name.
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// What is allowed.
    pub allowed: &'static str,
}

impl Settings {
    /// The thesis' basic method (docs/ipm.md §5): fixed centring `sigma` (`0 ≤ σ < 1`; the
    /// CLI's `--variant basic` uses 0.3), step fraction `gamma` (the CLI uses 0.9), and an
    /// iteration limit of 500.
    pub fn basic(sigma: f64, gamma: f64) -> Self {
        Settings {
            variant: Variant::Basic { sigma },
            gamma,
            max_iter: 500,
            ..Settings::default()
        }
    }

    /// Checks every field against its allowed range.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let positive = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SettingsError {
                    name,
                    value: v,
                    allowed: "a finite number > 0",
                })
            }
        };
        positive("tol_gap_rel", self.tol_gap_rel)?;
        positive("tol_gap_abs", self.tol_gap_abs)?;
        positive("tol_feas", self.tol_feas)?;
        positive("tol_infeas", self.tol_infeas)?;
        positive("tol_reduced", self.tol_reduced)?;
        if !(self.static_reg.is_finite() && self.static_reg >= 0.0) {
            return Err(SettingsError {
                name: "static_reg",
                value: self.static_reg,
                allowed: "a finite number >= 0",
            });
        }
        if self.max_iter == 0 {
            return Err(SettingsError {
                name: "max_iter",
                value: 0.0,
                allowed: "at least 1",
            });
        }
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            return Err(SettingsError {
                name: "gamma",
                value: self.gamma,
                allowed: "0 < gamma < 1",
            });
        }
        if let Variant::Basic { sigma } = self.variant
            && !(0.0..1.0).contains(&sigma)
        {
            return Err(SettingsError {
                name: "sigma",
                value: sigma,
                allowed: "0 <= sigma < 1",
            });
        }
        Ok(())
    }
}
