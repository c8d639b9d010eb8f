//! The chain's stiff linear loads taken implicitly: the springs of the joints, of the top
//! connection and of the constant-speed motor in the drift, their dampers in the kicks.
//!
//! **Springs.** The drift moves the bodies with A⁻¹ M v instead of v, A = M + (h²/4) K. That
//! is the leapfrog of the Hamiltonian ½ pᵀ A⁻¹ p + U(x): the same potential (statics, contact,
//! every load evaluated exactly as before) with the mass raised by (h²/4) K in the stiff
//! directions only, so the scheme stays symplectic and second order. On the linear springs
//! alone it is Newmark's average acceleration (β = ¼, γ = ½: the trapezoidal rule,
//! unconditionally stable, no numerical damping) and the other loads keep the leapfrog's
//! central difference, an implicit–explicit split in the manner of Hughes & Liu (1978). Its
//! stability bound no longer holds K: for explicit springs K_c (wall, stick), h²(K + K_c) <
//! 4 A = 4 M + h² K exactly when h² K_c < 4 M, their own bound. The price is in the stiff
//! modes only: a mode of ω runs at ω/√(1 + h²ω²/4), so the shear–rocking of the 1 m housing
//! bodies (1.2e4 rad/s) is computed at about half its frequency at h = 3e-4 s, while a mode of
//! 1e3 rad/s moves by 1 %.
//!
//! **Dampers.** The joints' and the top connection's dampers (Appx C) are linear in the chain's
//! coordinates, and each half kick takes them by backward Euler, (M + (h/2) C) v' = M v_e for
//! the explicitly kicked velocities v_e, as the torsional ones were taken before: stable for
//! any h c/m, exact in a steady slip. They act on the relative velocities of the joints' end
//! points with the levers along the bodies' axes, and on the relative rotation across and
//! about them; the loads (`joint::evaluate`) hold the springs only.
//!
//! **Why it is cheap.** About the straight BHA every joint is isotropic across its axis
//! (shear, shear, axial; bending, bending, torsion), so K and C do not turn with the spin, and
//! the six degrees of freedom of every body fall into four chains that do not couple: lateral
//! x with tilt θ_y, lateral y with −θ_x (the same matrix), axial z, and spin θ_z. Each is
//! tridiagonal (2×2 blocks laterally), factored once per step size by the Thomas algorithm; a
//! solve is two sweeps of a few multiply–adds per body. Coordinates: per body its velocity and
//! angular velocity in a frame that follows its tilt but not its spin ([`tilt_frame`]).

use crate::assembly::Assembly;
use crate::math::{self, Mat3, Vec3};
use crate::mud_motor::MotorMode;

/// Translation then rotation of one body, inertial.
pub(crate) type Dofs = [f64; 6];

/// One spring (or damper) set: across the axis (shear), along it, bending and torsion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Coefficients {
    shear: f64,
    axial: f64,
    bending: f64,
    torsion: f64,
}

/// A linear load of the chain about the straight BHA: per joint its coefficients and the half
/// lengths of the bodies below and above (the levers of its end points), and the top
/// connection's on the last body.
#[derive(Debug, Clone, Default)]
pub(crate) struct ChainOperator {
    joints: Vec<(Coefficients, f64, f64)>,
    top: Option<(Coefficients, f64)>,
}

impl ChainOperator {
    /// The springs: the joints', the top connection's and the constant-speed motor's (a
    /// torsional spring about the bearing).
    pub(crate) fn stiffness(a: &Assembly) -> Self {
        let motor = constant_speed(a).then_some(a.motor_spring.0);
        Self::of(a, motor, |j| {
            let (t, r) = (j.translational_stiffness, j.rotational_stiffness);
            Coefficients {
                shear: t[0],
                axial: t[2],
                bending: r[0],
                torsion: r[2],
            }
        })
        .with_top(
            a,
            a.top.map(|t| Coefficients {
                shear: t.lateral,
                axial: t.axial,
                bending: t.bending,
                torsion: t.torsion,
            }),
        )
    }

    /// The dampers in parallel with them (explicit, the constant-speed motor's, 500 N·m·s/rad
    /// between the bit's 0.2 and the housing body's 0.17 kg·m², held the step at 1.6e-4 s).
    pub(crate) fn damping(a: &Assembly) -> Self {
        let motor = constant_speed(a).then_some(a.motor_spring.1);
        Self::of(a, motor, |j| Coefficients {
            shear: j.translational_damping,
            axial: j.translational_damping,
            bending: j.rotational_damping,
            torsion: if j.bearing { 0.0 } else { j.rotational_damping },
        })
        .with_top(
            a,
            a.top.map(|t| Coefficients {
                shear: t.lateral_damping,
                axial: t.axial_damping,
                bending: t.bending_damping,
                torsion: t.torsion_damping,
            }),
        )
    }

    fn of(
        a: &Assembly,
        motor: Option<f64>,
        coefficients: impl Fn(&crate::joint::JointParams) -> Coefficients,
    ) -> Self {
        let joints = a
            .joints
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                let mut c = coefficients(joint);
                if j == 0 {
                    c.torsion += motor.unwrap_or(0.0);
                }
                (c, a.props[j].half_length, a.props[j + 1].half_length)
            })
            .collect();
        ChainOperator { joints, top: None }
    }

    fn with_top(mut self, a: &Assembly, top: Option<Coefficients>) -> Self {
        // The port's point is the last body's top end, as the top connection's lever.
        self.top = top.zip(a.props.last().map(|p| p.half_length));
        self
    }

    /// The operator's matrices: the lateral plane's 2×2 blocks and the axial and torsional
    /// chains' scalars, with `mass` on the diagonal and the rest scaled by `q`.
    fn matrices(&self, mass: &[Dofs], q: f64) -> Matrices {
        let n = mass.len();
        let mut m = Matrices {
            lateral: mass.iter().map(|m| [[m[0], 0.0], [0.0, m[4]]]).collect(),
            lateral_lower: vec![[[0.0; 2]; 2]; n.saturating_sub(1)],
            axial: mass.iter().map(|m| m[2]).collect(),
            axial_lower: vec![0.0; n.saturating_sub(1)],
            torsion: mass.iter().map(|m| m[5]).collect(),
            torsion_lower: vec![0.0; n.saturating_sub(1)],
        };
        for (j, (c, hl, hu)) in self.joints.iter().enumerate() {
            let (s, b) = (q * c.shear, q * c.bending);
            // Gap across the axis in the x–θ_y plane: x_l − h_l θ_l − x_u − h_u θ_u; bending on
            // θ_l − θ_u.
            add2(
                &mut m.lateral[j],
                [[s, -s * hl], [-s * hl, s * hl * hl + b]],
            );
            add2(
                &mut m.lateral[j + 1],
                [[s, s * hu], [s * hu, s * hu * hu + b]],
            );
            m.lateral_lower[j] = [[-s, s * hl], [-s * hu, s * hu * hl - b]];
            let (ka, kt) = (q * c.axial, q * c.torsion);
            m.axial[j] += ka;
            m.axial[j + 1] += ka;
            m.axial_lower[j] = -ka;
            m.torsion[j] += kt;
            m.torsion[j + 1] += kt;
            m.torsion_lower[j] = -kt;
        }
        if let (Some((c, h)), Some(last)) = (self.top, n.checked_sub(1)) {
            let (s, b) = (q * c.shear, q * c.bending);
            // Its point at −h along the axis: x − h θ_y.
            add2(&mut m.lateral[last], [[s, -s * h], [-s * h, s * h * h + b]]);
            m.axial[last] += q * c.axial;
            m.torsion[last] += q * c.torsion;
        }
        m
    }

    /// The joints' load on body `i` for the chain's velocities (or displacements) `x`:
    /// −(K x)_i without the top connection's part.
    pub(crate) fn joint_load_on(&self, i: usize, x: &[Dofs]) -> Dofs {
        let mut y = [0.0; 6];
        for j in i.saturating_sub(1)..(i + 1).min(self.joints.len()) {
            let (c, hl, hu) = self.joints[j];
            let (l, u) = (&x[j], &x[j + 1]);
            let lower = j == i;
            // Per plane (lateral, tilt t = sign θ): the y plane's tilt is −θ_x. Gap
            // g = u_l − h_l t_l − u_u − h_u t_u, bend t_l − t_u.
            for (dof, tilt, sign) in PLANES {
                let gap = l[dof] - hl * sign * l[tilt] - u[dof] - hu * sign * u[tilt];
                let (f, m) = (c.shear * gap, c.bending * sign * (l[tilt] - u[tilt]));
                if lower {
                    y[dof] -= f;
                    y[tilt] += sign * (hl * f - m);
                } else {
                    y[dof] += f;
                    y[tilt] += sign * (hu * f + m);
                }
            }
            let s = if lower { -1.0 } else { 1.0 };
            y[2] += s * c.axial * (l[2] - u[2]);
            y[5] += s * c.torsion * (l[5] - u[5]);
        }
        y
    }

    /// The top connection's load on the last body for its velocity (or displacement) `p`
    /// (the port's own motion left out): −(K_top p).
    pub(crate) fn top_load(&self, p: &Dofs) -> Dofs {
        let mut y = [0.0; 6];
        if let Some((c, h)) = self.top {
            // Its point at −h along the axis: g = u − h t.
            for (dof, tilt, sign) in PLANES {
                let f = c.shear * (p[dof] - h * sign * p[tilt]);
                y[dof] -= f;
                y[tilt] += sign * (h * f - c.bending * sign * p[tilt]);
            }
            y[2] -= c.axial * p[2];
            y[5] -= c.torsion * p[5];
        }
        y
    }

    /// The top connection's axial and torsional coefficient, and the motor's torsion.
    fn anchored(&self, a: &Assembly) -> (f64, f64, f64) {
        let (axial, torsion) = self.top.map_or((0.0, 0.0), |(c, _)| (c.axial, c.torsion));
        let motor = if constant_speed(a) {
            a.motor_spring.0
        } else {
            0.0
        };
        (axial, torsion, motor)
    }
}

fn constant_speed(a: &Assembly) -> bool {
    a.config.mud_motor.mode == MotorMode::ConstantSpeed && a.props.len() >= 2
}

/// The two lateral planes: (translation, tilt, sign of the tilt): x with θ_y, y with −θ_x,
/// in which the joints' matrix is the same.
const PLANES: [(usize, usize, f64); 2] = [(0, 4, 1.0), (1, 3, -1.0)];

type Mat2 = [[f64; 2]; 2];

fn add2(a: &mut Mat2, b: Mat2) {
    for r in 0..2 {
        for c in 0..2 {
            a[r][c] += b[r][c];
        }
    }
}

fn mul2(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

fn mul2v(a: &Mat2, v: [f64; 2]) -> [f64; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

fn transpose2(a: &Mat2) -> Mat2 {
    [[a[0][0], a[1][0]], [a[0][1], a[1][1]]]
}

/// The inverse of a symmetric positive definite 2×2 (every pivot of M + q K is one).
fn inverse2(a: &Mat2) -> Mat2 {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

/// M + q K in the four chains: block row i holds the diagonal; `*_lower[j]` is the block
/// (j + 1, j), its transpose (j, j + 1).
struct Matrices {
    lateral: Vec<Mat2>,
    lateral_lower: Vec<Mat2>,
    axial: Vec<f64>,
    axial_lower: Vec<f64>,
    torsion: Vec<f64>,
    torsion_lower: Vec<f64>,
}

/// A tridiagonal chain factored by the Thomas algorithm: per row the pivot's inverse, the
/// forward elimination's factor B_i S_{i−1}⁻¹ and the back substitution's S_i⁻¹ B_{i+1}ᵀ.
#[derive(Debug, Clone, Default)]
struct Thomas<T> {
    inv_pivot: Vec<T>,
    forward: Vec<T>,
    backward: Vec<T>,
}

/// What the Thomas algorithm needs of a block: a 2×2 in the lateral chains, a number in the
/// axial and spin chains.
trait Block: Copy {
    const ZERO: Self;
    fn times(&self, b: &Self) -> Self;
    fn minus(&self, b: &Self) -> Self;
    fn transposed(&self) -> Self;
    fn inverse(&self) -> Self;
}

impl Block for f64 {
    const ZERO: f64 = 0.0;
    fn times(&self, b: &f64) -> f64 {
        self * b
    }
    fn minus(&self, b: &f64) -> f64 {
        self - b
    }
    fn transposed(&self) -> f64 {
        *self
    }
    fn inverse(&self) -> f64 {
        1.0 / self
    }
}

impl Block for Mat2 {
    const ZERO: Mat2 = [[0.0; 2]; 2];
    fn times(&self, b: &Mat2) -> Mat2 {
        mul2(self, b)
    }
    fn minus(&self, b: &Mat2) -> Mat2 {
        let mut d = *self;
        add2(&mut d, [[-b[0][0], -b[0][1]], [-b[1][0], -b[1][1]]]);
        d
    }
    fn transposed(&self) -> Mat2 {
        transpose2(self)
    }
    fn inverse(&self) -> Mat2 {
        inverse2(self)
    }
}

impl<T: Block> Thomas<T> {
    fn new(diagonal: &[T], lower: &[T]) -> Self {
        let n = diagonal.len();
        let mut t = Thomas {
            inv_pivot: Vec::with_capacity(n),
            forward: Vec::with_capacity(n),
            backward: Vec::with_capacity(n),
        };
        for i in 0..n {
            let (mut pivot, mut forward) = (diagonal[i], T::ZERO);
            if i > 0 {
                let b = &lower[i - 1];
                forward = b.times(&t.inv_pivot[i - 1]);
                pivot = pivot.minus(&forward.times(&b.transposed()));
            }
            t.inv_pivot.push(pivot.inverse());
            t.forward.push(forward);
        }
        for i in 0..n {
            let back = lower
                .get(i)
                .map_or(T::ZERO, |b| t.inv_pivot[i].times(&b.transposed()));
            t.backward.push(back);
        }
        t
    }
}

/// M + q K factored for one q: per body the four chains' rows side by side, so a solve reads
/// each body's factors once.
#[derive(Debug, Clone, Default)]
pub(crate) struct Factored {
    q: f64,
    rows: Vec<Row>,
}

/// One body's row of the factored chains: the pivot's inverse, the forward elimination's factor
/// and the back substitution's, laterally (2×2, the same for both planes) and for the axial
/// and the spin chain.
#[derive(Debug, Clone, Copy, Default)]
struct Row {
    lateral: [Mat2; 3],
    axial: [f64; 3],
    torsion: [f64; 3],
}

impl Factored {
    fn new(op: &ChainOperator, mass: &[Dofs], q: f64) -> Self {
        let m = op.matrices(mass, q);
        let lateral = Thomas::<Mat2>::new(&m.lateral, &m.lateral_lower);
        let axial = Thomas::<f64>::new(&m.axial, &m.axial_lower);
        let torsion = Thomas::<f64>::new(&m.torsion, &m.torsion_lower);
        let rows = (0..mass.len())
            .map(|i| Row {
                lateral: [
                    lateral.inv_pivot[i],
                    lateral.forward[i],
                    lateral.backward[i],
                ],
                axial: [axial.inv_pivot[i], axial.forward[i], axial.backward[i]],
                torsion: [
                    torsion.inv_pivot[i],
                    torsion.forward[i],
                    torsion.backward[i],
                ],
            })
            .collect();
        Factored { q, rows }
    }

    /// Solve (M + q K) x = rhs in place: one forward and one backward sweep over the bodies,
    /// the four chains together (the y plane's tilt is −θ_x).
    fn solve(&self, x: &mut [Dofs]) {
        let n = x.len().min(self.rows.len());
        if n == 0 {
            return;
        }
        for i in 1..n {
            let (prev, this) = x.split_at_mut(i);
            let (p, y, r) = (&prev[i - 1], &mut this[0], &self.rows[i]);
            let f = &r.lateral[1];
            let (px, py) = ([p[0], p[4]], [p[1], -p[3]]);
            y[0] -= f[0][0] * px[0] + f[0][1] * px[1];
            y[4] -= f[1][0] * px[0] + f[1][1] * px[1];
            y[1] -= f[0][0] * py[0] + f[0][1] * py[1];
            y[3] += f[1][0] * py[0] + f[1][1] * py[1];
            y[2] -= r.axial[1] * p[2];
            y[5] -= r.torsion[1] * p[5];
        }
        let back = |y: &mut Dofs, r: &Row, next: Option<&Dofs>| {
            let (s, b) = (&r.lateral[0], &r.lateral[2]);
            let (yx, yy) = ([y[0], y[4]], [y[1], -y[3]]);
            let (mut ax, mut ay) = (mul2v(s, yx), mul2v(s, yy));
            let (mut az, mut at) = (r.axial[0] * y[2], r.torsion[0] * y[5]);
            if let Some(x) = next {
                let (bx, by) = (mul2v(b, [x[0], x[4]]), mul2v(b, [x[1], -x[3]]));
                ax = [ax[0] - bx[0], ax[1] - bx[1]];
                ay = [ay[0] - by[0], ay[1] - by[1]];
                az -= r.axial[2] * x[2];
                at -= r.torsion[2] * x[5];
            }
            *y = [ax[0], ay[0], az, -ay[1], ax[1], at];
        };
        back(&mut x[n - 1], &self.rows[n - 1], None);
        for i in (0..n - 1).rev() {
            let (this, after) = x.split_at_mut(i + 1);
            back(&mut this[i], &self.rows[i], Some(&after[0]));
        }
    }
}

/// How fast the springs' anchors move: the port (axial and spin) and the constant-speed
/// motor's reference (bit relative to housing).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Anchors {
    pub port_velocity: f64,
    pub port_speed: f64,
    pub motor_speed: f64,
}

/// What the integrator takes implicitly, made from the assembly and factored for the last
/// internal step; not saved (a restored BHA makes and factors it again, to the same bits).
#[derive(Debug, Clone, Default)]
pub(crate) struct Implicit {
    pub(crate) stiffness: ChainOperator,
    pub(crate) damping: ChainOperator,
    mass: Vec<Dofs>,
    /// Top axial, top torsional and motor spring: what the anchors pull with.
    anchored: (f64, f64, f64),
    drift: Factored,
    kick: Factored,
    /// The chain's velocities, sized once.
    work: Vec<Dofs>,
}

impl Implicit {
    pub(crate) fn new(a: &Assembly) -> Self {
        let stiffness = ChainOperator::stiffness(a);
        let damping = ChainOperator::damping(a);
        Implicit {
            anchored: stiffness.anchored(a),
            stiffness,
            damping,
            mass: a.props.iter().map(|p| p.mass_diagonal()).collect(),
            drift: Factored::default(),
            kick: Factored::default(),
            work: vec![[0.0; 6]; a.props.len()],
        }
    }

    /// Made for this many bodies (a restored or new BHA has none yet).
    pub(crate) fn bodies(&self) -> usize {
        self.mass.len()
    }

    /// The bodies' velocities into the work vector in the chain's coordinates ([`to_chain`]).
    fn gather(&mut self, bodies: &[crate::body::BodyState], rot: &[Mat3]) {
        for ((w, s), r) in self.work.iter_mut().zip(bodies).zip(rot) {
            *w = to_chain(s, r);
        }
    }

    /// The drift velocities: A⁻¹ (M v + (h²/4) K v_anchor), A = M + (h²/4) K; per body the
    /// translation (inertial) and the rotation rate (body frame).
    pub(crate) fn drift_velocities(
        &mut self,
        h: f64,
        bodies: &[crate::body::BodyState],
        rot: &[Mat3],
        anchors: Anchors,
    ) -> &[Dofs] {
        self.gather(bodies, rot);
        let mut work = std::mem::take(&mut self.work);
        self.drift_of(h, &mut work, anchors);
        for (w, r) in work.iter_mut().zip(rot) {
            let (velocity, spin) = from_chain(w, r);
            *w = [
                velocity[0],
                velocity[1],
                velocity[2],
                spin[0],
                spin[1],
                spin[2],
            ];
        }
        self.work = work;
        &self.work
    }

    /// The same in chain coordinates, in place: velocities in, drift velocities out.
    pub(crate) fn drift_of(&mut self, h: f64, v: &mut [Dofs], anchors: Anchors) {
        let q = 0.25 * h * h;
        if self.drift.q != q {
            self.drift = Factored::new(&self.stiffness, &self.mass, q);
        }
        for (w, m) in v.iter_mut().zip(&self.mass) {
            for k in 0..6 {
                w[k] *= m[k];
            }
        }
        let (ka, kt, km) = self.anchored;
        if let Some(top) = v.last_mut() {
            top[2] += q * ka * anchors.port_velocity;
            top[5] += q * kt * anchors.port_speed;
        }
        if v.len() >= 2 {
            v[0][5] += q * km * anchors.motor_speed;
            v[1][5] -= q * km * anchors.motor_speed;
        }
        self.drift.solve(v);
    }

    /// The dampers over a half kick of `h`: (M + h C) v' = M v, in place on the bodies.
    pub(crate) fn damp(&mut self, h: f64, bodies: &mut [crate::body::BodyState], rot: &[Mat3]) {
        self.gather(bodies, rot);
        let mut work = std::mem::take(&mut self.work);
        self.damp_of(h, &mut work);
        for ((w, s), r) in work.iter().zip(bodies).zip(rot) {
            (s.velocity, s.angular_velocity) = from_chain(w, r);
        }
        self.work = work;
    }

    /// The same in chain coordinates, in place.
    pub(crate) fn damp_of(&mut self, h: f64, v: &mut [Dofs]) {
        if self.kick.q != h {
            self.kick = Factored::new(&self.damping, &self.mass, h);
        }
        for (w, m) in v.iter_mut().zip(&self.mass) {
            for k in 0..6 {
                w[k] *= m[k];
            }
        }
        self.kick.solve(v);
    }

    /// The linear dampers' load on body `i` at the bodies' velocities, the joints' and the top
    /// connection's (without the port's motion): force inertial, torque in the body frame.
    pub(crate) fn damper_load(
        &mut self,
        i: usize,
        bodies: &[crate::body::BodyState],
        rot: &[Mat3],
    ) -> (Vec3, Vec3) {
        self.gather(bodies, rot);
        let mut y = self.damping.joint_load_on(i, &self.work);
        if i + 1 == self.work.len() {
            let top = self.damping.top_load(&self.work[i]);
            y.iter_mut().zip(top).for_each(|(y, t)| *y += t);
        }
        split(y, &rot[i])
    }
}

/// A body's velocity in the chain's coordinates: the translation (inertial), the rotation
/// across its own axis (its inertial x and y; the z follows, the rotation being square to the
/// axis) and the spin about its own axis.
fn to_chain(s: &crate::body::BodyState, rot: &Mat3) -> Dofs {
    let axis = math::column_z(rot);
    let spin = s.angular_velocity[2];
    let across = math::sub(
        math::mat_vec(rot, s.angular_velocity),
        math::scale(spin, axis),
    );
    let v = s.velocity;
    [v[0], v[1], v[2], across[0], across[1], spin]
}

/// The velocity and the body-frame angular velocity of chain coordinates `c`.
fn from_chain(c: &Dofs, rot: &Mat3) -> (Vec3, Vec3) {
    let z = math::column_z(rot);
    let across = [c[3], c[4], -(c[3] * z[0] + c[4] * z[1]) / z[2]];
    let w = math::add(across, math::scale(c[5], z));
    ([c[0], c[1], c[2]], math::mat_t_vec(rot, w))
}

/// Force (inertial) and torque (body frame) of a generalised load `y` in the chain's
/// coordinates: the torque τ whose power τ·ω is y's for every ω.
fn split(y: Dofs, rot: &Mat3) -> (Vec3, Vec3) {
    let z = math::column_z(rot);
    let tz = z[2] * (y[5] - y[3] * z[0] - y[4] * z[1]);
    let tau = [y[3] + tz * z[0] / z[2], y[4] + tz * z[1] / z[2], tz];
    ([y[0], y[1], y[2]], math::mat_t_vec(rot, tau))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::{directional, Perturb};
    use crate::{Bha, Config};

    /// The operator's load on every body, flattened: −K x.
    fn loads(op: &ChainOperator, x: &[f64]) -> Vec<f64> {
        let chain: Vec<Dofs> = x
            .chunks_exact(6)
            .map(|c| c.try_into().expect("6"))
            .collect();
        let n = chain.len();
        (0..n)
            .flat_map(|i| {
                let mut y = op.joint_load_on(i, &chain);
                if i + 1 == n {
                    let top = op.top_load(&chain[i]);
                    y.iter_mut().zip(top).for_each(|(y, t)| *y += t);
                }
                y
            })
            .collect()
    }

    /// A deterministic perturbation with a share of every degree of freedom.
    fn perturbation(dim: usize, seed: usize, size: f64) -> Vec<f64> {
        (0..dim)
            .map(|i| (((i + 7 * seed) as f64 * 0.754_877_666).fract() - 0.5) * size)
            .collect()
    }

    /// The default BHA straight and unloaded (no gravity, wall or bit load), where the joints'
    /// springs and dampers, the port's and the constant-speed motor's are linear to first order.
    fn unloaded() -> Bha {
        let config = Config {
            gravity: 0.0,
            wall_contact: false,
            settle_at_start: false,
            fluid_lateral_damping: 0.0,
            fluid_axial_damping: 0.0,
            fluid_spin_damping: 0.0,
            ..Config::default()
        };
        assert_eq!(config.mud_motor.mode, MotorMode::ConstantSpeed);
        Bha::new(&config).expect("the default BHA builds")
    }

    /// Their stiffness by central differences of the unit's own loads is K.
    #[test]
    fn chain_stiffness_is_the_loads_derivative() {
        let mut bha = unloaded();
        let base = bha.state.bodies.clone();
        let k = ChainOperator::stiffness(&bha.assembly);
        let dim = 6 * base.len();
        let mut worst: f64 = 0.0;
        for seed in 0..4 {
            let u = perturbation(dim, seed, 1e-4);
            let mut du = vec![0.0; dim];
            directional(&mut bha, &base, &u, Perturb::Displacement, &mut du);
            let ku: Vec<f64> = loads(&k, &u).iter().map(|y| -y).collect();
            let scale = ku.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let err = du
                .iter()
                .zip(&ku)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            worst = worst.max(err / scale);
        }
        // Central differences of loads of ~1e2 N over 1e-7 m at 10 m from the origin: 1e-6 is
        // their round-off; a wrong lever or a missing spring is O(1).
        assert!(
            worst < 1e-5,
            "K u differs from the loads' derivative by {worst:e}"
        );
    }

    /// The loads hold no damper of the chain (the kicks take them), and C is the joints' and
    /// the top connection's dampers as the thesis writes them (eq 5.8–5.9, Appx C), computed
    /// here on their own at the straight BHA: c (v_A − v_B) at the end points, c_r (ω_l − ω_u),
    /// and the top's on its point's velocity and its rotation.
    #[test]
    fn the_kicks_dampers_are_the_joints_and_the_tops() {
        let mut bha = unloaded();
        bha.assembly.config.mud_motor.mode = MotorMode::None;
        bha.implicit = Implicit::default();
        let base = bha.state.bodies.clone();
        let a = bha.assembly.clone();
        let c = ChainOperator::damping(&a);
        let n = base.len();
        let dim = 6 * n;
        let cross = crate::math::cross;
        for seed in 0..4 {
            let v = perturbation(dim, seed, 1e-2);
            let at = |i: usize| -> (Vec3, Vec3) {
                (
                    [v[6 * i], v[6 * i + 1], v[6 * i + 2]],
                    [v[6 * i + 3], v[6 * i + 4], v[6 * i + 5]],
                )
            };
            let mut want = vec![0.0; dim];
            let mut add = |i: usize, f: Vec3, t: Vec3| {
                for k in 0..3 {
                    want[6 * i + k] += f[k];
                    want[6 * i + 3 + k] += t[k];
                }
            };
            for (j, joint) in a.joints.iter().enumerate() {
                let (r_a, r_b) = (
                    [0.0, 0.0, -a.props[j].half_length],
                    [0.0, 0.0, a.props[j + 1].half_length],
                );
                let ((vl, wl), (vu, wu)) = (at(j), at(j + 1));
                let gap_rate =
                    math::sub(math::add(vl, cross(wl, r_a)), math::add(vu, cross(wu, r_b)));
                let f = math::scale(joint.translational_damping, gap_rate);
                let mut w_rel = math::sub(wl, wu);
                if joint.bearing {
                    w_rel[2] = 0.0;
                }
                let t = math::scale(joint.rotational_damping, w_rel);
                add(
                    j,
                    math::scale(-1.0, f),
                    math::sub(cross(r_a, math::scale(-1.0, f)), t),
                );
                add(j + 1, f, math::add(cross(r_b, f), t));
            }
            let top = a.top.expect("the default BHA hangs from the port");
            let lever = [0.0, 0.0, -a.props[n - 1].half_length];
            let (vt, wt) = at(n - 1);
            let point = math::add(vt, cross(wt, lever));
            let f = [
                -top.lateral_damping * point[0],
                -top.lateral_damping * point[1],
                -top.axial_damping * point[2],
            ];
            let t = [
                -top.bending_damping * wt[0],
                -top.bending_damping * wt[1],
                -top.torsion_damping * wt[2],
            ];
            add(n - 1, f, math::add(cross(lever, f), t));
            let got = loads(&c, &v);
            let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = got
                .iter()
                .zip(&want)
                .fold(0.0f64, |m, (g, w)| m.max((g - w).abs()));
            assert!(
                worst < 1e-12 * scale,
                "C v differs by {worst:e} of {scale:e}"
            );
            let mut left = vec![0.0; dim];
            directional(&mut bha, &base, &v, Perturb::Velocity, &mut left);
            let kept = left.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(
                kept < 1e-9 * scale,
                "the loads keep {kept:e} of dampers of {scale:e}"
            );
        }
    }

    /// The solves are (M + q K)⁻¹: multiplying their answer back gives the right-hand side.
    #[test]
    fn solves_invert_mass_plus_operator() {
        let bha = Bha::new(&Config::default()).expect("the default BHA builds");
        let mut implicit = Implicit::new(&bha.assembly);
        let n = bha.assembly.props.len();
        let rhs: Vec<Dofs> = (0..n)
            .map(|i| std::array::from_fn(|k| ((6 * i + k) as f64 * 0.618).fract() - 0.5))
            .collect();
        let h = 3e-4;
        for (op, q) in [
            (implicit.stiffness.clone(), 0.25 * h * h),
            (implicit.damping.clone(), h),
        ] {
            // Solve for M x = rhs scaled back: the solves take velocities, M v their right side.
            let mut x: Vec<Dofs> = rhs
                .iter()
                .zip(&implicit.mass)
                .map(|(r, m)| std::array::from_fn(|k| r[k] / m[k]))
                .collect();
            if q < 1e-6 {
                implicit.drift_of(h, &mut x, Anchors::default());
            } else {
                implicit.damp_of(h, &mut x);
            }
            let flat: Vec<f64> = x.iter().flatten().copied().collect();
            let kx = loads(&op, &flat);
            for i in 0..n {
                for k in 0..6 {
                    let m = implicit.mass[i][k];
                    let ax = m * x[i][k] - q * kx[6 * i + k];
                    assert!(
                        (ax - rhs[i][k]).abs() <= 1e-9 * m.max(1.0),
                        "body {i} dof {k}: {ax} against {}",
                        rhs[i][k]
                    );
                }
            }
        }
    }
}
