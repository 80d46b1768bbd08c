//! The optimiser's node guidance: the parameter sets (Table 4.1 and the closed-loop sets), the
//! node layout of a decision vector (Eq 4.42) and the guidance that interpolates the decoded
//! nodes over E_hat.

use super::closed_loop::{self, NodeSteering, Steering};
use super::error::GuidanceError;
use super::hermite::MonotoneHermite;
use super::interface::{Guidance, GuidanceCommand, GuidanceInput, ThrottleCommand};
use super::throttle::{ThrottleLaw, ThrottleLimits};
use crate::vehicle::TvcMode;
use serde::{Deserialize, Serialize};

/// How the thrust magnitude is set (Table 4.1 rows).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustMagnitude {
    /// Equivalence ratio phi is a node parameter.
    Phi,
    /// Throttle factor F_T is a node parameter: thrust = F_T * T(phi = 1) and fuel flow =
    /// F_T * mdot(phi = 1) (thesis section 6.3.1: "an equivalence ratio of 1.0 is taken ... after
    /// which the resulting thrust magnitude is multiplied with the throttle factor").
    ThrottleFactor,
    /// The throttle law (Eq 4.36-4.40) sets phi; no magnitude parameter in the decision vector.
    ThrottleLaw,
}

/// How the thrust direction is set (Table 4.1 columns).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustDirection {
    /// Thrust along the body x-axis.
    NoTvc,
    /// Thrust-elevation angle eps_T is a node parameter.
    EpsT,
    /// TVC trim fraction F_TVC is a node parameter.
    Ftvc,
}

/// One guidance parameter of the decision vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlParam {
    /// Normalised energy state of the node (Eq 4.41).
    EHat,
    /// Angle of attack, rad.
    Alpha,
    /// Commanded flight-path angle gamma_c, rad (closed-loop `gamma-*` sets).
    Gamma,
    /// Commanded flight-path angle rate, rad/s (closed-loop `gammadot-*` sets).
    GammaDot,
    /// Equivalence ratio.
    Phi,
    /// Throttle factor F_T.
    ThrottleFactor,
    /// Thrust-elevation angle, rad.
    EpsT,
    /// TVC trim fraction.
    Ftvc,
}

/// A row of Table 4.1 (thrust-magnitude and thrust-direction settings, alpha nodes), or one of
/// its closed-loop variants (gamma_c or gamma_dot_c nodes instead of alpha, thesis section 8.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ParameterSet {
    pub magnitude: ThrustMagnitude,
    pub direction: ThrustDirection,
    /// What the second node parameter sets (alpha for the nine sets of Table 4.1).
    #[serde(default)]
    pub steering: Steering,
}

impl ParameterSet {
    /// All nine sets of Table 4.1, in the table's order.
    pub const ALL: [ParameterSet; 9] = {
        use ThrustDirection as D;
        use ThrustMagnitude as M;
        [
            ParameterSet::new(M::ThrottleLaw, D::NoTvc),
            ParameterSet::new(M::ThrottleLaw, D::EpsT),
            ParameterSet::new(M::ThrottleLaw, D::Ftvc),
            ParameterSet::new(M::Phi, D::NoTvc),
            ParameterSet::new(M::Phi, D::EpsT),
            ParameterSet::new(M::Phi, D::Ftvc),
            ParameterSet::new(M::ThrottleFactor, D::NoTvc),
            ParameterSet::new(M::ThrottleFactor, D::EpsT),
            ParameterSet::new(M::ThrottleFactor, D::Ftvc),
        ]
    };

    pub const fn new(magnitude: ThrustMagnitude, direction: ThrustDirection) -> Self {
        Self {
            magnitude,
            direction,
            steering: Steering::Alpha,
        }
    }

    /// The same thrust settings with another steering.
    pub const fn with_steering(self, steering: Steering) -> Self {
        Self {
            magnitude: self.magnitude,
            direction: self.direction,
            steering,
        }
    }

    /// The nine sets of Table 4.1 with gamma_c nodes, then the nine with gamma_dot_c nodes
    /// (closed loop, thesis section 8.2), in the table's order.
    pub fn closed_loop() -> Vec<ParameterSet> {
        [Steering::Gamma, Steering::GammaDot]
            .iter()
            .flat_map(|&st| Self::ALL.iter().map(move |p| p.with_steering(st)))
            .collect()
    }

    /// Every set: Table 4.1 and the closed-loop variants.
    pub fn every() -> Vec<ParameterSet> {
        let mut v = Self::ALL.to_vec();
        v.extend(Self::closed_loop());
        v
    }

    /// Parses `{alpha|gamma|gammadot}-{phi|ft|law}[-{eps|ftvc}]` (case-insensitive).
    pub fn parse(s: &str) -> Result<Self, GuidanceError> {
        let lower = s.trim().to_ascii_lowercase();
        Self::every()
            .into_iter()
            .find(|p| p.name() == lower)
            .ok_or_else(|| GuidanceError::UnknownParameterSet(s.to_string()))
    }

    /// Canonical name, e.g. `alpha-phi-eps`, `gamma-law`, `gammadot-law-ftvc`.
    pub fn name(&self) -> &'static str {
        use Steering as S;
        use ThrustDirection as D;
        use ThrustMagnitude as M;
        match (self.steering, self.magnitude, self.direction) {
            (S::Alpha, M::Phi, D::NoTvc) => "alpha-phi",
            (S::Alpha, M::Phi, D::EpsT) => "alpha-phi-eps",
            (S::Alpha, M::Phi, D::Ftvc) => "alpha-phi-ftvc",
            (S::Alpha, M::ThrottleFactor, D::NoTvc) => "alpha-ft",
            (S::Alpha, M::ThrottleFactor, D::EpsT) => "alpha-ft-eps",
            (S::Alpha, M::ThrottleFactor, D::Ftvc) => "alpha-ft-ftvc",
            (S::Alpha, M::ThrottleLaw, D::NoTvc) => "alpha-law",
            (S::Alpha, M::ThrottleLaw, D::EpsT) => "alpha-law-eps",
            (S::Alpha, M::ThrottleLaw, D::Ftvc) => "alpha-law-ftvc",
            (S::Gamma, M::Phi, D::NoTvc) => "gamma-phi",
            (S::Gamma, M::Phi, D::EpsT) => "gamma-phi-eps",
            (S::Gamma, M::Phi, D::Ftvc) => "gamma-phi-ftvc",
            (S::Gamma, M::ThrottleFactor, D::NoTvc) => "gamma-ft",
            (S::Gamma, M::ThrottleFactor, D::EpsT) => "gamma-ft-eps",
            (S::Gamma, M::ThrottleFactor, D::Ftvc) => "gamma-ft-ftvc",
            (S::Gamma, M::ThrottleLaw, D::NoTvc) => "gamma-law",
            (S::Gamma, M::ThrottleLaw, D::EpsT) => "gamma-law-eps",
            (S::Gamma, M::ThrottleLaw, D::Ftvc) => "gamma-law-ftvc",
            (S::GammaDot, M::Phi, D::NoTvc) => "gammadot-phi",
            (S::GammaDot, M::Phi, D::EpsT) => "gammadot-phi-eps",
            (S::GammaDot, M::Phi, D::Ftvc) => "gammadot-phi-ftvc",
            (S::GammaDot, M::ThrottleFactor, D::NoTvc) => "gammadot-ft",
            (S::GammaDot, M::ThrottleFactor, D::EpsT) => "gammadot-ft-eps",
            (S::GammaDot, M::ThrottleFactor, D::Ftvc) => "gammadot-ft-ftvc",
            (S::GammaDot, M::ThrottleLaw, D::NoTvc) => "gammadot-law",
            (S::GammaDot, M::ThrottleLaw, D::EpsT) => "gammadot-law-eps",
            (S::GammaDot, M::ThrottleLaw, D::Ftvc) => "gammadot-law-ftvc",
        }
    }

    /// The second node parameter: alpha, gamma_c or gamma_dot_c.
    pub fn steering_param(&self) -> ControlParam {
        match self.steering {
            Steering::Alpha => ControlParam::Alpha,
            Steering::Gamma => ControlParam::Gamma,
            Steering::GammaDot => ControlParam::GammaDot,
        }
    }

    /// The parameters of the decision vector, in layout order (Table 4.1 last column; the
    /// closed-loop sets have gamma_c or gamma_dot_c in alpha's place).
    pub fn params(&self) -> Vec<ControlParam> {
        let mut v = vec![ControlParam::EHat, self.steering_param()];
        match self.magnitude {
            ThrustMagnitude::Phi => v.push(ControlParam::Phi),
            ThrustMagnitude::ThrottleFactor => v.push(ControlParam::ThrottleFactor),
            ThrustMagnitude::ThrottleLaw => {}
        }
        match self.direction {
            ThrustDirection::NoTvc => {}
            ThrustDirection::EpsT => v.push(ControlParam::EpsT),
            ThrustDirection::Ftvc => v.push(ControlParam::Ftvc),
        }
        v
    }

    /// Number of parameters per node, including E_hat and alpha.
    pub fn n_params(&self) -> usize {
        2 + usize::from(self.magnitude != ThrustMagnitude::ThrottleLaw)
            + usize::from(self.direction != ThrustDirection::NoTvc)
    }
}

impl std::fmt::Display for ParameterSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Values of every guidance parameter at one node (the fixed first node is the initial state).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodeValues {
    pub e_hat: f64,
    /// The steering parameter: alpha (rad), gamma_c (rad) or gamma_dot_c (rad/s), depending on
    /// the parameter set.
    pub alpha_rad: f64,
    /// phi or F_T, depending on the parameter set (unused for the throttle law).
    pub magnitude: f64,
    /// eps_T (rad) or F_TVC, depending on the parameter set (unused without TVC).
    pub direction: f64,
}

/// Decision-vector layout of Eq 4.42 with the first node fixed (n_fixed = 1, Eq 5.26):
/// `[E_hat_2..n, alpha_2..n, (phi|F_T)_2..n, (eps_T|F_TVC)_2..n]`, i.e. parameter-major
/// blocks of `n_nodes - 1` values each, in the order of [`ParameterSet::params`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct NodeLayout {
    pub set: ParameterSet,
    /// Total number of nodes including the fixed first node.
    pub n_nodes: usize,
}

/// Nodes closer than this in E_hat are merged (a spline needs strictly increasing abscissae).
pub const E_HAT_DUPLICATE_TOL: f64 = 1e-9;

impl NodeLayout {
    pub fn new(set: ParameterSet, n_nodes: usize) -> Result<Self, GuidanceError> {
        if n_nodes < 2 {
            return Err(GuidanceError::TooFewNodes(n_nodes));
        }
        Ok(Self { set, n_nodes })
    }

    /// Free nodes per parameter.
    pub fn n_free(&self) -> usize {
        self.n_nodes.saturating_sub(1)
    }

    /// Decision-vector dimension D = m (n - n_fixed) (Eq 5.26).
    pub fn dim(&self) -> usize {
        self.set.n_params() * self.n_free()
    }

    /// Index in the decision vector of parameter `p` at free node `k` (0-based over the free
    /// nodes), if the set contains `p`.
    pub fn index(&self, p: ControlParam, k: usize) -> Option<usize> {
        let block = self.set.params().iter().position(|&q| q == p)?;
        (k < self.n_free()).then_some(block * self.n_free() + k)
    }

    /// Decodes a decision vector into the node guidance. Nodes are sorted by E_hat (stable);
    /// nodes whose E_hat coincide within [`E_HAT_DUPLICATE_TOL`] are merged into one node
    /// holding the mean of their values, except that the fixed first node's values win when it
    /// is one of them. Angles in the decision vector are in radians.
    pub fn decode(&self, x: &[f64], initial: &NodeValues) -> Result<NodeGuidance, GuidanceError> {
        self.decode_with(x, initial, ThrottleLimits::default())
    }

    /// [`decode`](Self::decode) with explicit throttle-law limits (used when the magnitude is
    /// the throttle law).
    pub fn decode_with(
        &self,
        x: &[f64],
        initial: &NodeValues,
        limits: ThrottleLimits,
    ) -> Result<NodeGuidance, GuidanceError> {
        if self.n_nodes < 2 {
            return Err(GuidanceError::TooFewNodes(self.n_nodes));
        }
        if x.len() != self.dim() {
            return Err(GuidanceError::WrongLength {
                expected: self.dim(),
                got: x.len(),
            });
        }
        if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(GuidanceError::NonFinite { index, value });
        }
        for (name, v) in [
            ("e_hat", initial.e_hat),
            ("alpha", initial.alpha_rad),
            ("magnitude", initial.magnitude),
            ("direction", initial.direction),
        ] {
            if !v.is_finite() {
                return Err(GuidanceError::Interpolation(format!(
                    "initial node {name} is not finite ({v})"
                )));
            }
        }
        let nf = self.n_free();
        let get = |p: ControlParam, k: usize, default: f64| -> f64 {
            self.index(p, k).map_or(default, |i| x[i])
        };
        let mag_param = match self.set.magnitude {
            ThrustMagnitude::Phi => ControlParam::Phi,
            ThrustMagnitude::ThrottleFactor => ControlParam::ThrottleFactor,
            ThrustMagnitude::ThrottleLaw => ControlParam::Phi, // absent: default used
        };
        let dir_param = match self.set.direction {
            ThrustDirection::EpsT => ControlParam::EpsT,
            ThrustDirection::Ftvc => ControlParam::Ftvc,
            ThrustDirection::NoTvc => ControlParam::EpsT, // absent: default used
        };
        // (e_hat, alpha, magnitude, direction, fixed)
        let mut nodes: Vec<(f64, f64, f64, f64, bool)> = Vec::with_capacity(self.n_nodes);
        nodes.push((
            initial.e_hat,
            initial.alpha_rad,
            initial.magnitude,
            initial.direction,
            true,
        ));
        for k in 0..nf {
            nodes.push((
                x[self.index(ControlParam::EHat, k).unwrap_or(k)],
                get(self.set.steering_param(), k, initial.alpha_rad),
                get(mag_param, k, initial.magnitude),
                get(dir_param, k, initial.direction),
                false,
            ));
        }
        nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut xs = Vec::with_capacity(nodes.len());
        let mut cols: [Vec<f64>; 3] = [
            Vec::with_capacity(nodes.len()),
            Vec::with_capacity(nodes.len()),
            Vec::with_capacity(nodes.len()),
        ];
        let mut i = 0;
        while i < nodes.len() {
            let mut j = i + 1;
            while j < nodes.len() && nodes[j].0 - nodes[i].0 <= E_HAT_DUPLICATE_TOL {
                j += 1;
            }
            let group = &nodes[i..j];
            let (e, a, m, d) = if let Some(f) = group.iter().find(|n| n.4) {
                (f.0, f.1, f.2, f.3)
            } else {
                let c = group.len() as f64;
                (
                    group.iter().map(|n| n.0).sum::<f64>() / c,
                    group.iter().map(|n| n.1).sum::<f64>() / c,
                    group.iter().map(|n| n.2).sum::<f64>() / c,
                    group.iter().map(|n| n.3).sum::<f64>() / c,
                )
            };
            xs.push(e);
            cols[0].push(a);
            cols[1].push(m);
            cols[2].push(d);
            i = j;
        }
        let [ca, cm, cd] = cols;
        Ok(NodeGuidance {
            set: self.set,
            alpha: MonotoneHermite::new(xs.clone(), ca)?,
            magnitude: MonotoneHermite::new(xs.clone(), cm)?,
            direction: MonotoneHermite::new(xs, cd)?,
            law: ThrottleLaw::new(limits),
            steer: NodeSteering::new(0.0, 0.0, 12f64.to_radians()),
            e_hat0: initial.e_hat,
            hints: [0; 3],
        })
    }
}

/// The optimiser's guidance: parameters interpolated over E_hat between decoded nodes.
#[derive(Clone, Debug)]
pub struct NodeGuidance {
    pub set: ParameterSet,
    /// The steering interpolant: alpha, gamma_c or gamma_dot_c over E_hat.
    pub alpha: MonotoneHermite,
    pub magnitude: MonotoneHermite,
    pub direction: MonotoneHermite,
    /// Used when `set.magnitude == ThrottleLaw`.
    pub law: ThrottleLaw,
    /// Closed-loop steering (gamma and gamma_dot sets): its initial alpha and alpha range are
    /// set by the problem ([`NodeGuidance::with_steering`]).
    pub steer: NodeSteering,
    /// E_hat of the fixed first node (the initial state).
    pub e_hat0: f64,
    /// Node intervals of the last `command` (alpha, magnitude, direction), where the next
    /// interpolation starts its search ([`MonotoneHermite::eval_from`]: same values).
    hints: [usize; 3],
}

impl NodeGuidance {
    /// Sets the closed-loop steering's initial alpha and its alpha range (rad).
    pub fn with_steering(
        mut self,
        alpha0_rad: f64,
        alpha_min_rad: f64,
        alpha_max_rad: f64,
    ) -> Self {
        let limiter = self.steer.trim_limiter;
        self.steer = NodeSteering::new(alpha0_rad, alpha_min_rad, alpha_max_rad);
        self.steer.trim_limiter = limiter;
        self
    }

    /// Turns the trim-aware alpha limiter on (`Some`) or off
    /// ([`closed_loop::TrimLimiter`]; every steering kind, alpha sets included).
    pub fn with_trim_limiter(mut self, limiter: Option<closed_loop::TrimLimiter>) -> Self {
        self.steer.trim_limiter = limiter;
        self
    }

    /// The command at `input`: the interpolants the parameter set uses, the throttle law by
    /// `law` (phi) and, for the gamma sets, the commanded flight-path angle rate by `gamma_rate`
    /// (hold: the per-step integral; continuous: the integral as a state), then the alpha of that
    /// rate. The throttle is evaluated first (its law may update state).
    fn command_with(
        &mut self,
        input: &GuidanceInput<'_>,
        law: impl FnOnce(&mut ThrottleLaw, &GuidanceInput<'_>) -> f64,
        gamma_alpha: impl FnOnce(&mut NodeSteering, &GuidanceInput<'_>, f64, TvcMode) -> f64,
        hold: bool,
    ) -> GuidanceCommand {
        // Only the interpolants the parameter set uses are evaluated.
        let x = input.e_hat;
        let mut hints = self.hints;
        let [ha, hm, hd] = &mut hints;
        let throttle = match self.set.magnitude {
            ThrustMagnitude::Phi => ThrottleCommand::Phi(self.magnitude.eval_from(x, hm)),
            ThrustMagnitude::ThrottleFactor => {
                ThrottleCommand::ThrottleFactor(self.magnitude.eval_from(x, hm))
            }
            ThrustMagnitude::ThrottleLaw => ThrottleCommand::Phi(law(&mut self.law, input)),
        };
        let tvc = match self.set.direction {
            ThrustDirection::NoTvc => TvcMode::Off,
            _ => self.tvc(self.direction.eval_from(x, hd)),
        };
        let steer = self.alpha.eval_from(x, ha);
        self.hints = hints;
        let alpha_rad = match self.set.steering {
            // An alpha set's node value is not clamped to the steering range, as before.
            Steering::Alpha => self.steer.trim_limited(input, tvc, steer, !hold),
            Steering::Gamma => gamma_alpha(&mut self.steer, input, steer, tvc),
            Steering::GammaDot if hold => self.steer.alpha_for_rate_hold(input, steer, tvc),
            Steering::GammaDot => self.steer.alpha_for_rate(input, steer, tvc),
        };
        GuidanceCommand {
            alpha_rad,
            throttle,
            tvc,
        }
    }

    fn at(&self, e_hat: f64) -> (f64, f64, f64) {
        (
            self.alpha.eval(e_hat),
            self.magnitude.eval(e_hat),
            self.direction.eval(e_hat),
        )
    }

    fn tvc(&self, dir: f64) -> TvcMode {
        match self.set.direction {
            ThrustDirection::NoTvc => TvcMode::Off,
            ThrustDirection::EpsT => TvcMode::EpsT { eps_t_rad: dir },
            ThrustDirection::Ftvc => TvcMode::Ftvc { fraction: dir },
        }
    }
}

impl Guidance for NodeGuidance {
    fn command(&mut self, input: &GuidanceInput<'_>) -> GuidanceCommand {
        self.command_with(
            input,
            |law, u| law.command(u),
            |steer, u, gamma_c, tvc| {
                let rate = steer.gamma_rate_step(u, gamma_c);
                steer.alpha_for_rate_hold(u, rate, tvc)
            },
            true,
        )
    }

    fn needs_forces(&self) -> bool {
        self.set.magnitude == ThrustMagnitude::ThrottleLaw || self.set.steering != Steering::Alpha
    }

    fn supports_continuous(&self) -> bool {
        true
    }

    /// `[int_q, int_qdot, int_na]` of the throttle law, the steering's gamma-error integral and
    /// (closed-loop sets) the angle of attack, which follows the steering's inversion through
    /// the first-order lag [`ALPHA_LAG_S`](closed_loop::ALPHA_LAG_S).
    fn continuous_states(&self) -> usize {
        5
    }

    fn continuous_init(&mut self, _input: &GuidanceInput<'_>, z: &mut [f64]) {
        z[4] = self.steer.alpha0_rad;
    }

    /// The throttle law's ([`throttle::INTEGRAL_FLOORS`]: not error-controlled), then 1 rad s and
    /// 1 rad.
    fn continuous_state_floors(&self, floors: &mut [f64]) {
        floors[..3].copy_from_slice(&super::throttle::INTEGRAL_FLOORS);
        floors[3..5].fill(1.0);
    }

    fn command_continuous(
        &mut self,
        input: &GuidanceInput<'_>,
        z: &[f64],
        dz: &mut [f64],
    ) -> GuidanceCommand {
        let (dz_law, dz_steer) = dz.split_at_mut(3);
        let mut cmd = self.command_with(
            input,
            |law, u| law.command_continuous(u, &z[..3], dz_law),
            |steer, u, gamma_c, tvc| {
                let (_, de, alpha) = steer.gamma_rate_command(u, gamma_c, z[3], tvc);
                dz_steer[0] = de;
                alpha
            },
            false,
        );
        if self.set.steering != Steering::Alpha {
            // cmd.alpha_rad is the inversion's alpha from the input's controls; the command is
            // the alpha state, which follows it.
            let (alpha, rate) = self.steer.alpha_lagged(z[4], cmd.alpha_rad);
            dz_steer[1] = rate;
            cmd.alpha_rad = alpha;
        }
        cmd
    }

    /// The throttle law reads the held thrust, drag and n_a only (Eq 4.36-4.40).
    fn needs_thrust_max_and_gravity(&self) -> bool {
        false
    }

    fn initial_command(&self) -> GuidanceCommand {
        let (steer, mag, dir) = self.at(self.e_hat0);
        let alpha = match self.set.steering {
            Steering::Alpha => steer,
            Steering::Gamma | Steering::GammaDot => self.steer.alpha0_rad,
        };
        let throttle = match self.set.magnitude {
            ThrustMagnitude::Phi => ThrottleCommand::Phi(mag),
            ThrustMagnitude::ThrottleFactor => ThrottleCommand::ThrottleFactor(mag),
            ThrustMagnitude::ThrottleLaw => ThrottleCommand::Phi(self.law.limits.phi_max),
        };
        GuidanceCommand {
            alpha_rad: alpha,
            throttle,
            tvc: self.tvc(dir),
        }
    }
}
