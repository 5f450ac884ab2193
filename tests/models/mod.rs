//! The test models, each declared once: the same tokens feed `#[lagrangian]` and, through
//! `stringify!`, the runtime entry point.
#![allow(dead_code)]

use eom::Lagrangian;

/// Declares a struct with `#[lagrangian($attr)]` and its attribute text as `$attr_text`.
macro_rules! model {
    ($name:ident, $text:ident, [$($field:ident),*], $($attr:tt)*) => {
        #[eom::lagrangian($($attr)*)]
        #[derive(Debug, Clone, Copy)]
        pub struct $name { $(pub $field: f64),* }
        pub const $text: &str = stringify!($($attr)*);
    };
}

model!(
    DoublePendulum,
    DOUBLE_PENDULUM,
    [m, l1, l2, g],
    coordinates(theta1, theta2),
    inputs(f),
    kinetic = m / 2.0
        * (l1.powi(2) * dot(theta1).powi(2)
            + l1 * l2 * dot(theta1) * dot(theta2) * (theta2 - theta1).cos()
            + l2.powi(2) / 3.0 * dot(theta2).powi(2)),
    potential = m * g * (l1 * (1.0 - theta1.cos()) + l2 / 2.0 * (1.0 - theta2.cos())),
    force(f, along = l1 * theta1.sin() + l2 * theta2.sin()),
);

// MEIR-3DOF-EIG: wall–k–m–k–m–2k–2m, written as springs and masses.
model!(
    Chain3,
    CHAIN3,
    [m, k],
    coordinates(q1, q2, q3),
    kinetic =
        m / 2.0 * dot(q1).powi(2) + m / 2.0 * dot(q2).powi(2) + 2.0 * m / 2.0 * dot(q3).powi(2),
    potential =
        k / 2.0 * q1.powi(2) + k / 2.0 * (q2 - q1).powi(2) + 2.0 * k / 2.0 * (q3 - q2).powi(2),
);

// MEIR-TORSION-RBM: free-free disks on two shafts.
model!(
    Torsion3,
    TORSION3,
    [i1, i2, i3, k1, k2],
    coordinates(th1, th2, th3),
    kinetic = 0.5 * (i1 * dot(th1).powi(2) + i2 * dot(th2).powi(2) + i3 * dot(th3).powi(2)),
    potential = 0.5 * (k1 * (th2 - th1).powi(2) + k2 * (th3 - th2).powi(2)),
);

// A point mass in a frame rotating at constant omega, held by springs along the frame's axes.
model!(
    RotatingFrame,
    ROTATING_FRAME,
    [m, omega, kx, ky],
    coordinates(x, y),
    kinetic = m / 2.0 * ((dot(x) - omega * y).powi(2) + (dot(y) + omega * x).powi(2)),
    potential = kx / 2.0 * x.powi(2) + ky / 2.0 * y.powi(2),
);

// A pendulum linearized upright.
model!(
    InvertedPendulum,
    INVERTED_PENDULUM,
    [m, l, g],
    coordinates(theta),
    kinetic = m / 2.0 * l.powi(2) * dot(theta).powi(2),
    potential = -m * g * l * theta.cos(),
    equilibrium(theta = PI),
);

// A mass hanging from a spring under gravity (x downward from the spring's free length).
model!(
    HangingSpring,
    HANGING_SPRING,
    [m, k, g, c],
    coordinates(x),
    inputs(y),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 2.0 * (x - y).powi(2) - m * g * x,
    dissipation = c / 2.0 * dot(x).powi(2),
    equilibrium(x = m * g / k),
);

// The same with a wrong declared equilibrium.
model!(
    WrongEquilibrium,
    WRONG_EQUILIBRIUM,
    [m, k, g],
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 2.0 * x.powi(2) - m * g * x,
    equilibrium(x = 2.0 * m * g / k),
);

// A follower force (circulatory): the force on q1 proportional to q2.
model!(
    FollowerForce,
    FOLLOWER_FORCE,
    [m, k, p],
    coordinates(q1, q2),
    kinetic = m / 2.0 * (dot(q1).powi(2) + dot(q2).powi(2)),
    potential = k / 2.0 * (q1.powi(2) + q2.powi(2)),
    generalized_force(q1 = p * q2),
);

/// The derivation of a model by the runtime entry point.
pub fn runtime<M: Lagrangian>(attribute: &str) -> eom::RuntimeModel {
    eom::RuntimeModel::new(attribute, M::PARAMETERS).unwrap_or_else(|e| panic!("{e}"))
}

// An elastic pendulum: a mass on a spring of rest length l0, coordinates r (length) and theta.
model!(
    ElasticPendulum,
    ELASTIC_PENDULUM,
    [m, k, l0, g],
    coordinates(r, theta),
    kinetic = m / 2.0 * (dot(r).powi(2) + r.powi(2) * dot(theta).powi(2)),
    potential = k / 2.0 * (r - l0).powi(2) - m * g * r * theta.cos(),
    equilibrium(solve(r = 0.1 * l0, theta = 0.3)),
);

// A cart (mass mc) with a pendulum of point mass mp on a massless rod l, linearized upright.
model!(
    CartPole,
    CART_POLE,
    [mc, mp, l, g],
    coordinates(x, theta),
    inputs(f),
    kinetic = (mc + mp) / 2.0 * dot(x).powi(2)
        + mp * l * dot(x) * dot(theta) * theta.cos()
        + mp / 2.0 * l.powi(2) * dot(theta).powi(2),
    potential = -mp * g * l * theta.cos(),
    force(f, along = x),
    equilibrium(theta = PI),
);

// A kinetic energy that loses a velocity at theta = π/2: M(q) is singular there.
model!(
    DegenerateMass,
    DEGENERATE_MASS,
    [m, j, k],
    coordinates(x, theta),
    kinetic = m / 2.0 * (dot(x) * theta.cos()).powi(2) + j / 2.0 * dot(theta).powi(2),
    potential = k / 2.0 * (x.powi(2) + theta.powi(2)),
);

// A constant force and no spring: no equilibrium exists, Newton cannot converge.
model!(
    NoEquilibrium,
    NO_EQUILIBRIUM,
    [m, g],
    coordinates(x),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = m * g * x,
    equilibrium(solve(x = 1.0)),
);

// A 5-link planar pendulum of point masses on massless links, absolute angles from the vertical.
model!(
    FiveLink,
    FIVE_LINK,
    [m, l, g],
    coordinates(a1, a2, a3, a4, a5),
    kinetic = m / 2.0
        * ((l * a1.cos() * dot(a1)).powi(2)
            + (l * a1.sin() * dot(a1)).powi(2)
            + (l * a1.cos() * dot(a1) + l * a2.cos() * dot(a2)).powi(2)
            + (l * a1.sin() * dot(a1) + l * a2.sin() * dot(a2)).powi(2)
            + (l * a1.cos() * dot(a1) + l * a2.cos() * dot(a2) + l * a3.cos() * dot(a3)).powi(2)
            + (l * a1.sin() * dot(a1) + l * a2.sin() * dot(a2) + l * a3.sin() * dot(a3)).powi(2)
            + (l * a1.cos() * dot(a1)
                + l * a2.cos() * dot(a2)
                + l * a3.cos() * dot(a3)
                + l * a4.cos() * dot(a4))
            .powi(2)
            + (l * a1.sin() * dot(a1)
                + l * a2.sin() * dot(a2)
                + l * a3.sin() * dot(a3)
                + l * a4.sin() * dot(a4))
            .powi(2)
            + (l * a1.cos() * dot(a1)
                + l * a2.cos() * dot(a2)
                + l * a3.cos() * dot(a3)
                + l * a4.cos() * dot(a4)
                + l * a5.cos() * dot(a5))
            .powi(2)
            + (l * a1.sin() * dot(a1)
                + l * a2.sin() * dot(a2)
                + l * a3.sin() * dot(a3)
                + l * a4.sin() * dot(a4)
                + l * a5.sin() * dot(a5))
            .powi(2)),
    potential =
        -m * g * l * (5.0 * a1.cos() + 4.0 * a2.cos() + 3.0 * a3.cos() + 2.0 * a4.cos() + a5.cos()),
);

// A kinetic energy that misses the velocity of y: M is singular at every configuration.
model!(
    MissingVelocity,
    MISSING_VELOCITY,
    [m, k],
    coordinates(x, y),
    kinetic = m / 2.0 * dot(x).powi(2),
    potential = k / 2.0 * (x.powi(2) + y.powi(2)),
);
