//! Adaptive Dormand–Prince 5(4) integration of `ẏ = f(t, y)` with dense output and event location.
//! The conventions are documented on [`DormandPrince`].
use crate::Error;

/// Nodes `c` of the Dormand–Prince tableau.
const C: [f64; 6] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0];
/// Coefficients `a` of the Dormand–Prince tableau (lower triangle, by row).
const A: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ],
];
/// Fifth-order weights `b`.
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// Error weights `b − b̂` (seven stages, the last is the FSAL stage at `t + h`).
const E: [f64; 7] = [
    -71.0 / 57600.0,
    0.0,
    71.0 / 16695.0,
    -71.0 / 1920.0,
    17253.0 / 339200.0,
    -22.0 / 525.0,
    1.0 / 40.0,
];
/// Shampine's continuous extension: `y(t₀ + θh) = y₀ + h Σᵢ kᵢ Σⱼ Pᵢⱼ θʲ⁺¹`.
const P: [[f64; 4]; 7] = [
    [
        1.0,
        -8048581381.0 / 2820520608.0,
        8663915743.0 / 2820520608.0,
        -12715105075.0 / 11282082432.0,
    ],
    [0.0, 0.0, 0.0, 0.0],
    [
        0.0,
        131558114200.0 / 32700410799.0,
        -68118460800.0 / 10900136933.0,
        87487479700.0 / 32700410799.0,
    ],
    [
        0.0,
        -1754552775.0 / 470086768.0,
        14199869525.0 / 1410260304.0,
        -10690763975.0 / 1880347072.0,
    ],
    [
        0.0,
        127303824393.0 / 49829197408.0,
        -318862633887.0 / 49829197408.0,
        701980252875.0 / 199316789632.0,
    ],
    [
        0.0,
        -282668133.0 / 205662961.0,
        2019193451.0 / 616988883.0,
        -1453857185.0 / 822651844.0,
    ],
    [
        0.0,
        40617522.0 / 29380423.0,
        -110615467.0 / 29380423.0,
        69997945.0 / 29380423.0,
    ],
];

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
const ERROR_EXPONENT: f64 = -1.0 / 5.0;

/// How the scaled local error is reduced to one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorNorm {
    /// Root mean square of `errⱼ / (atol + rtol · max(|y₀ⱼ|, |y₁ⱼ|))` (SciPy `solve_ivp`,
    /// Hairer's DOPRI5). The default.
    #[default]
    Rms,
    /// Maximum of the same ratios (MATLAB ode45's infinity norm).
    Max,
}

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Direction {
    /// Both directions.
    #[default]
    Either,
    /// From negative to positive only.
    Rising,
    /// From positive to negative only.
    Falling,
}

/// A boxed event function `g(t, y)`.
type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;

/// A scalar function `g(t, y)` whose zero crossings are located during the integration (see
/// [`DormandPrince::solve_with_events`]).
///
/// ```
/// use eom_core::numeric::{Direction, DormandPrince, Event};
/// // A ball dropped from 1 m: y = [height, velocity]; stop when it reaches the ground.
/// let mut ground = [Event::new(|_t, y| y[0]).direction(Direction::Falling).terminal(true)];
/// let sol = DormandPrince::new().rtol(1e-10).atol(1e-12).solve_with_events(
///     |_t, y, dy| {
///         dy[0] = y[1];
///         dy[1] = -9.81;
///     },
///     0.0,
///     &[1.0, 0.0],
///     10.0,
///     &[],
///     &mut ground,
/// )?;
/// assert_eq!(sol.terminated_by, Some(0));
/// assert!((sol.final_time - (2.0f64 / 9.81).sqrt()).abs() < 1e-9);
/// # Ok::<(), eom_core::Error>(())
/// ```
pub struct Event<'a> {
    function: EventFn<'a>,
    direction: Direction,
    terminal: bool,
}

impl<'a> Event<'a> {
    /// An event at the zeros of `g(t, y)`, in either direction, not terminal.
    pub fn new(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Self {
        Event {
            function: Box::new(g),
            direction: Direction::Either,
            terminal: false,
        }
    }
    /// Only crossings in this direction count.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }
    /// The integration stops at the first crossing of this event.
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.terminal = terminal;
        self
    }
}

impl std::fmt::Debug for Event<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish_non_exhaustive()
    }
}

/// A located zero crossing of an event function.
#[derive(Debug, Clone, PartialEq)]
pub struct EventHit {
    /// Index of the event in the slice passed to the solver.
    pub event: usize,
    /// Time of the crossing (located to a few ulps of `t` on the dense output).
    pub t: f64,
    /// State at the crossing.
    pub state: Vec<f64>,
}

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OdeStats {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected step attempts.
    pub rejected_steps: usize,
    /// Evaluations of the right-hand side (including the initial-step rule).
    pub rhs_evaluations: usize,
}

/// The result of [`DormandPrince::solve`]: states at the requested times only.
#[derive(Debug, Clone, PartialEq)]
pub struct OdeSolution {
    /// The requested output times that were reached (all of them unless a terminal event fired).
    pub times: Vec<f64>,
    /// `states[k]` is `y(times[k])`.
    pub states: Vec<Vec<f64>>,
    /// Where the integration stopped: `t_end`, or the time of a terminal event.
    pub final_time: f64,
    /// The state at `final_time`.
    pub final_state: Vec<f64>,
    /// Every located event crossing, in time order.
    pub events: Vec<EventHit>,
    /// Index of the terminal event that stopped the run, if one did.
    pub terminated_by: Option<usize>,
    /// Work counters.
    pub stats: OdeStats,
}

/// The adaptive Dormand–Prince 5(4) integrator and its settings (a builder).
///
/// ```
/// use eom_core::numeric::DormandPrince;
/// // ẏ = −y, y(0) = 1, sampled at t = 1.
/// let sol = DormandPrince::new()
///     .rtol(1e-10)
///     .atol(1e-12)
///     .solve(|_t, y, dy| dy[0] = -y[0], 0.0, &[1.0], 1.0, &[1.0])?;
/// assert!((sol.states[0][0] - (-1.0f64).exp()).abs() < 1e-10);
/// # Ok::<(), eom_core::Error>(())
/// ```
///
/// Adaptive Dormand–Prince 5(4) integration of `ẏ = f(t, y)` with dense output and event
/// location.
///
/// Each step advances the fifth-order solution (local extrapolation) and estimates the local
/// error from the embedded fourth-order one:
///
/// ```text
/// y₁ = y₀ + h Σᵢ bᵢ kᵢ,     err = h Σᵢ eᵢ kᵢ   (e = b − b̂, 7 stages with FSAL)
/// ‖err‖ = sqrt( (1/n) Σⱼ (errⱼ / (atol + rtol · max(|y₀ⱼ|, |y₁ⱼ|)))² )
/// ```
///
/// and accepts it when `‖err‖ < 1`. The step-size controller, the error norm and the initial
/// step are those of SciPy's `solve_ivp(method="RK45")` (safety 0.9, factor limits 0.2 and 10,
/// exponent −1/5, no growth right after a rejection, Hairer's initial-step rule), so the same
/// problem takes the same accepted steps; the default tolerances are MATLAB ode45's
/// (`RelTol = 1e-3`, `AbsTol = 1e-6`). MATLAB's max-norm is available as [`ErrorNorm::Max`].
///
/// Output is produced only at the requested times, from Shampine's quartic continuous extension
/// of each accepted step, so a long run holds no more than was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct DormandPrince {
    rtol: f64,
    atol: Vec<f64>,
    first_step: Option<f64>,
    max_step: f64,
    max_steps: usize,
    norm: ErrorNorm,
}

impl Default for DormandPrince {
    fn default() -> Self {
        DormandPrince {
            rtol: 1e-3,
            atol: vec![1e-6],
            first_step: None,
            max_step: f64::INFINITY,
            max_steps: 1_000_000,
            norm: ErrorNorm::Rms,
        }
    }
}

impl DormandPrince {
    /// The integrator with MATLAB ode45's defaults: `rtol = 1e-3`, `atol = 1e-6`, no maximum
    /// step, a budget of 10⁶ step attempts.
    pub fn new() -> Self {
        Self::default()
    }
    /// Relative tolerance (values below `100 ε` are raised to `100 ε`, as SciPy does).
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.rtol = rtol;
        self
    }
    /// One absolute tolerance for every component.
    pub fn atol(mut self, atol: f64) -> Self {
        self.atol = vec![atol];
        self
    }
    /// An absolute tolerance per component (its length must equal the state's).
    pub fn atol_per_component(mut self, atol: Vec<f64>) -> Self {
        self.atol = atol;
        self
    }
    /// The first step to try, instead of Hairer's rule.
    pub fn first_step(mut self, h: f64) -> Self {
        self.first_step = Some(h);
        self
    }
    /// The largest step allowed.
    pub fn max_step(mut self, h: f64) -> Self {
        self.max_step = h;
        self
    }
    /// The budget of step attempts (accepted plus rejected) before
    /// [`Error::StepBudgetExhausted`].
    pub fn max_steps(mut self, steps: usize) -> Self {
        self.max_steps = steps;
        self
    }
    /// The error norm ([`ErrorNorm::Rms`] by default).
    pub fn norm(mut self, norm: ErrorNorm) -> Self {
        self.norm = norm;
        self
    }

    /// Integrates `ẏ = f(t, y)` from `(t0, y0)` to `t_end` (either direction) and returns the
    /// states at `output_times`, which must be finite, lie in `[t0, t_end]` and be ordered in the
    /// direction of integration (they may be empty: then only the final state is returned).
    ///
    /// `rhs(t, y, dy)` writes `f(t, y)` into `dy`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a per-component `atol` of the wrong length,
    /// [`Error::NonFiniteValue`] for a non-finite setting, time or initial state,
    /// [`Error::InvalidArgument`] for a negative tolerance, a `max_step` that is not positive or
    /// a zero `first_step`,
    /// [`Error::InvalidTimeGrid`] for unusable output times, and during the run
    /// [`Error::NonFiniteState`], [`Error::StepSizeUnderflow`] and
    /// [`Error::StepBudgetExhausted`].
    pub fn solve<F>(
        &self,
        rhs: F,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        output_times: &[f64],
    ) -> Result<OdeSolution, Error>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        self.solve_with_events(rhs, t0, y0, t_end, output_times, &mut [])
    }

    /// [`solve`](Self::solve), also locating the zero crossings of `events` (by bisection with
    /// regula falsi on the dense output, to a few ulps of `t`). A terminal event stops the run
    /// at its crossing; output times after it are not produced.
    ///
    /// # Errors
    /// As [`solve`](Self::solve); a non-finite event value is [`Error::NonFiniteValue`].
    pub fn solve_with_events<F>(
        &self,
        mut rhs: F,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        output_times: &[f64],
        events: &mut [Event<'_>],
    ) -> Result<OdeSolution, Error>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let n = y0.len();
        self.validate(t0, y0, t_end, output_times)?;
        let atol_of = |j: usize| -> f64 {
            if self.atol.len() == 1 {
                self.atol[0]
            } else {
                self.atol[j]
            }
        };
        let rtol = self.rtol.max(100.0 * f64::EPSILON);
        let direction = if t_end >= t0 { 1.0 } else { -1.0 };
        let mut stats = OdeStats::default();

        let mut t = t0;
        let mut y = y0.to_vec();
        // Stage derivatives k₀…k₆, stored contiguously: k[s * n + j].
        let mut k = vec![0.0; 7 * n];
        let mut y_stage = vec![0.0; n];
        let mut y_new = vec![0.0; n];
        let mut dense = vec![0.0; 4 * n];

        let mut out_times = Vec::with_capacity(output_times.len());
        let mut out_states = Vec::with_capacity(output_times.len());
        let mut next_out = 0;
        while next_out < output_times.len() && output_times[next_out] - t0 == 0.0 {
            out_times.push(t0);
            out_states.push(y.clone());
            next_out += 1;
        }

        let mut hits = Vec::new();
        let mut g_old: Vec<f64> = Vec::with_capacity(events.len());
        for (index, ev) in events.iter_mut().enumerate() {
            let g = (ev.function)(t0, &y);
            check_event_value(index, t0, g)?;
            g_old.push(g);
        }

        if t_end - t0 == 0.0 || n == 0 {
            return Ok(OdeSolution {
                times: out_times,
                states: out_states,
                final_time: t0,
                final_state: y,
                events: hits,
                terminated_by: None,
                stats,
            });
        }

        {
            let (k0, _) = k.split_at_mut(n);
            rhs(t, &y, k0);
        }
        stats.rhs_evaluations += 1;
        check_state(t, &k[..n])?;

        let mut h_abs = match self.first_step {
            Some(h) => h.abs().min((t_end - t0).abs()),
            None => {
                let (k0, rest) = k.split_at_mut(n);
                let k1 = &mut rest[..n];
                stats.rhs_evaluations += 1;
                initial_step(
                    &mut rhs,
                    t0,
                    &y,
                    t_end,
                    self.max_step,
                    k0,
                    k1,
                    &mut y_stage,
                    rtol,
                    &atol_of,
                )
            }
        };

        let mut terminated_by = None;
        let mut attempts = 0usize;
        while direction * (t - t_end) < 0.0 {
            let min_step = 10.0 * (next_after(t, direction) - t).abs();
            if h_abs > self.max_step {
                h_abs = self.max_step;
            } else if h_abs < min_step {
                h_abs = min_step;
            }
            let mut rejected = false;
            let (t_new, h) = loop {
                if h_abs < min_step {
                    return Err(Error::StepSizeUnderflow { t, h: h_abs });
                }
                if attempts >= self.max_steps {
                    return Err(Error::StepBudgetExhausted { t, steps: attempts });
                }
                attempts += 1;
                let mut t_new = t + direction * h_abs;
                if direction * (t_new - t_end) > 0.0 {
                    t_new = t_end;
                }
                let h = t_new - t;
                h_abs = h.abs();

                // Stages 1…5.
                for s in 1..6 {
                    for j in 0..n {
                        let mut acc = 0.0;
                        for (i, a) in A[s].iter().enumerate().take(s) {
                            acc += a * k[i * n + j];
                        }
                        y_stage[j] = y[j] + h * acc;
                    }
                    let (_, rest) = k.split_at_mut(s * n);
                    rhs(t + C[s] * h, &y_stage, &mut rest[..n]);
                }
                for j in 0..n {
                    let mut acc = 0.0;
                    for (i, b) in B.iter().enumerate() {
                        acc += b * k[i * n + j];
                    }
                    y_new[j] = y[j] + h * acc;
                }
                {
                    let (_, rest) = k.split_at_mut(6 * n);
                    rhs(t + h, &y_new, &mut rest[..n]);
                }
                stats.rhs_evaluations += 6;
                check_state(t_new, &y_new)?;

                let mut acc = 0.0f64;
                for j in 0..n {
                    let mut err = 0.0;
                    for (i, e) in E.iter().enumerate() {
                        err += e * k[i * n + j];
                    }
                    let scale = atol_of(j) + rtol * y[j].abs().max(y_new[j].abs());
                    let ratio = h * err / scale;
                    match self.norm {
                        ErrorNorm::Rms => acc += ratio * ratio,
                        ErrorNorm::Max => acc = acc.max(ratio.abs()),
                    }
                }
                let error_norm = match self.norm {
                    ErrorNorm::Rms => (acc / n as f64).sqrt(),
                    ErrorNorm::Max => acc,
                };
                if !error_norm.is_finite() {
                    // A stage produced NaN/inf (already excluded for y_new) or overflow: shrink.
                    let component =
                        (0..n).find(|&j| !k[j..].iter().step_by(n).all(|v| v.is_finite()));
                    if let Some(component) = component {
                        return Err(Error::NonFiniteState { t, component });
                    }
                }
                if error_norm < 1.0 {
                    let mut factor = if error_norm == 0.0 {
                        MAX_FACTOR
                    } else {
                        MAX_FACTOR.min(SAFETY * error_norm.powf(ERROR_EXPONENT))
                    };
                    if rejected {
                        factor = factor.min(1.0);
                    }
                    h_abs *= factor;
                    break (t_new, h);
                }
                h_abs *= MIN_FACTOR.max(SAFETY * error_norm.powf(ERROR_EXPONENT));
                rejected = true;
                stats.rejected_steps += 1;
            };
            stats.accepted_steps += 1;

            // Dense-output coefficients Q = Kᵀ P (n × 4).
            for j in 0..n {
                for p in 0..4 {
                    let mut acc = 0.0;
                    for (i, row) in P.iter().enumerate() {
                        acc += k[i * n + j] * row[p];
                    }
                    dense[p * n + j] = acc;
                }
            }
            let step = DenseStep {
                t_old: t,
                h,
                y_old: &y,
                q: &dense,
            };

            // Events on this step.
            let mut stop_at: Option<(f64, usize)> = None;
            if !events.is_empty() {
                let mut found: Vec<(f64, usize)> = Vec::new();
                for (index, ev) in events.iter_mut().enumerate() {
                    let g_new = (ev.function)(t_new, &y_new);
                    check_event_value(index, t_new, g_new)?;
                    let g0 = g_old[index];
                    let crosses = match ev.direction {
                        Direction::Either => {
                            (g0 < 0.0 && g_new >= 0.0) || (g0 > 0.0 && g_new <= 0.0)
                        }
                        Direction::Rising => g0 < 0.0 && g_new >= 0.0,
                        Direction::Falling => g0 > 0.0 && g_new <= 0.0,
                    };
                    if crosses {
                        let te =
                            locate_root(&mut ev.function, &step, t, g0, t_new, g_new, &mut y_stage);
                        found.push((te, index));
                    }
                    g_old[index] = g_new;
                }
                found.sort_by(|a, b| (direction * a.0).total_cmp(&(direction * b.0)));
                for (te, index) in found {
                    let mut state = vec![0.0; n];
                    step.eval(te, &mut state);
                    hits.push(EventHit {
                        event: index,
                        t: te,
                        state,
                    });
                    if events[index].terminal {
                        stop_at = Some((te, index));
                        break;
                    }
                }
            }
            let t_reach = stop_at.map_or(t_new, |(te, _)| te);

            while next_out < output_times.len()
                && direction * (output_times[next_out] - t_reach) <= 0.0
            {
                let to = output_times[next_out];
                let mut state = vec![0.0; n];
                if to - t_new == 0.0 {
                    state.copy_from_slice(&y_new);
                } else {
                    step.eval(to, &mut state);
                }
                out_times.push(to);
                out_states.push(state);
                next_out += 1;
            }

            if let Some((te, index)) = stop_at {
                let mut state = vec![0.0; n];
                step.eval(te, &mut state);
                terminated_by = Some(index);
                t = te;
                y = state;
                break;
            }

            t = t_new;
            std::mem::swap(&mut y, &mut y_new);
            k.copy_within(6 * n..7 * n, 0);
        }

        Ok(OdeSolution {
            times: out_times,
            states: out_states,
            final_time: t,
            final_state: y,
            events: hits,
            terminated_by,
            stats,
        })
    }

    fn validate(&self, t0: f64, y0: &[f64], t_end: f64, output_times: &[f64]) -> Result<(), Error> {
        let n = y0.len();
        if self.atol.len() != 1 && self.atol.len() != n {
            return Err(Error::DimensionMismatch {
                matrix: "absolute tolerance vector",
                expected: (n, 1),
                found: (self.atol.len(), 1),
            });
        }
        for (name, v) in [("t0", t0), ("t_end", t_end), ("rtol", self.rtol)] {
            finite(name, v)?;
        }
        for &a in &self.atol {
            finite("atol", a)?;
            if a < 0.0 {
                return Err(Error::InvalidArgument {
                    argument: "atol",
                    value: a,
                    requirement: "non-negative",
                });
            }
        }
        if self.rtol < 0.0 {
            return Err(Error::InvalidArgument {
                argument: "rtol",
                value: self.rtol,
                requirement: "non-negative",
            });
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(Error::InvalidArgument {
                argument: "max_step",
                value: self.max_step,
                requirement: "positive (infinite for no limit)",
            });
        }
        if let Some(h) = self.first_step {
            finite("first_step", h)?;
            if h == 0.0 {
                return Err(Error::InvalidArgument {
                    argument: "first_step",
                    value: h,
                    requirement: "nonzero",
                });
            }
        }
        if let Some(j) = y0.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFiniteValue {
                name: format!("initial state component {j}"),
                value: y0[j],
            });
        }
        check_output_times(t0, t_end, output_times)
    }
}

/// Checks that output times are finite, inside `[t0, t_end]` and ordered in the direction of
/// integration.
pub(crate) fn check_output_times(t0: f64, t_end: f64, times: &[f64]) -> Result<(), Error> {
    let direction = if t_end >= t0 { 1.0 } else { -1.0 };
    let (lo, hi) = if t_end >= t0 {
        (t0, t_end)
    } else {
        (t_end, t0)
    };
    for (i, &tk) in times.iter().enumerate() {
        if !tk.is_finite() {
            return Err(Error::InvalidTimeGrid {
                reason: format!("output time {i} is {tk}"),
            });
        }
        if tk < lo || tk > hi {
            return Err(Error::InvalidTimeGrid {
                reason: format!("output time {i} ({tk}) lies outside the interval [{lo}, {hi}]"),
            });
        }
        if i > 0 && direction * (tk - times[i - 1]) < 0.0 {
            return Err(Error::InvalidTimeGrid {
                reason: format!(
                    "output time {i} ({tk}) comes before output time {} ({}) in the direction of integration",
                    i - 1,
                    times[i - 1]
                ),
            });
        }
    }
    Ok(())
}

fn finite(name: &str, v: f64) -> Result<(), Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFiniteValue {
            name: name.to_string(),
            value: v,
        })
    }
}

fn check_state(t: f64, y: &[f64]) -> Result<(), Error> {
    match y.iter().position(|v| !v.is_finite()) {
        Some(component) => Err(Error::NonFiniteState { t, component }),
        None => Ok(()),
    }
}

fn check_event_value(index: usize, t: f64, g: f64) -> Result<(), Error> {
    if g.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFiniteValue {
            name: format!("event function {index} at t = {t}"),
            value: g,
        })
    }
}

/// The next floating-point number after `t` towards `direction · ∞`.
fn next_after(t: f64, direction: f64) -> f64 {
    if t.is_nan() || t.is_infinite() {
        return t;
    }
    let up = direction > 0.0;
    if t == 0.0 {
        let tiny = f64::from_bits(1);
        return if up { tiny } else { -tiny };
    }
    let bits = t.to_bits();
    let toward_larger_magnitude = (t > 0.0) == up;
    f64::from_bits(if toward_larger_magnitude {
        bits + 1
    } else {
        bits - 1
    })
}

/// Hairer's initial step (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.4), as in SciPy's
/// `select_initial_step` with error-estimator order 4. `f0` holds `f(t0, y0)`; `f1` and `y1`
/// are scratch.
#[allow(clippy::too_many_arguments)]
fn initial_step<F, A>(
    rhs: &mut F,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    max_step: f64,
    f0: &[f64],
    f1: &mut [f64],
    y1: &mut [f64],
    rtol: f64,
    atol_of: &A,
) -> f64
where
    F: FnMut(f64, &[f64], &mut [f64]),
    A: Fn(usize) -> f64,
{
    let n = y0.len();
    let interval = (t_end - t0).abs();
    let direction = if t_end >= t0 { 1.0 } else { -1.0 };
    let rms = |f: &dyn Fn(usize) -> f64| -> f64 {
        ((0..n).map(|j| f(j).powi(2)).sum::<f64>() / n as f64).sqrt()
    };
    let scale = |j: usize| atol_of(j) + y0[j].abs() * rtol;
    let d0 = rms(&|j| y0[j] / scale(j));
    let d1 = rms(&|j| f0[j] / scale(j));
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(interval);
    for j in 0..n {
        y1[j] = y0[j] + h0 * direction * f0[j];
    }
    rhs(t0 + h0 * direction, y1, f1);
    let d2 = rms(&|j| (f1[j] - f0[j]) / scale(j)) / h0;
    let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / 5.0)
    };
    (100.0 * h0).min(h1).min(interval).min(max_step)
}

/// One accepted step's continuous extension.
struct DenseStep<'a> {
    t_old: f64,
    h: f64,
    y_old: &'a [f64],
    /// `q[p * n + j]`, p = 0…3.
    q: &'a [f64],
}

impl DenseStep<'_> {
    /// Writes `y(t)` for `t` in the step into `out`.
    #[allow(clippy::needless_range_loop)] // four coefficient rows indexed alike
    fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.y_old.len();
        let x = (t - self.t_old) / self.h;
        let (x1, x2, x3, x4) = (x, x * x, x * x * x, x * x * x * x);
        for j in 0..n {
            let poly = self.q[j] * x1
                + self.q[n + j] * x2
                + self.q[2 * n + j] * x3
                + self.q[3 * n + j] * x4;
            out[j] = self.y_old[j] + self.h * poly;
        }
    }
}

/// Locates a sign change of `g` between `(ta, ga)` and `(tb, gb)` on the dense output, by the
/// Illinois variant of regula falsi safeguarded by bisection, to `4 ε max(|t|, 1)`.
fn locate_root(
    g: &mut EventFn<'_>,
    step: &DenseStep<'_>,
    mut ta: f64,
    mut ga: f64,
    mut tb: f64,
    mut gb: f64,
    scratch: &mut [f64],
) -> f64 {
    if gb == 0.0 {
        return tb;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        let tol = 4.0 * f64::EPSILON * ta.abs().max(tb.abs()).max(1.0);
        if (tb - ta).abs() <= tol {
            break;
        }
        let mut tm = (ta * gb - tb * ga) / (gb - ga);
        let lo = ta.min(tb);
        let hi = ta.max(tb);
        if !tm.is_finite() || tm <= lo || tm >= hi {
            tm = 0.5 * (ta + tb);
        }
        step.eval(tm, scratch);
        let gm = g(tm, scratch);
        if !gm.is_finite() {
            break;
        }
        if gm == 0.0 {
            return tm;
        }
        if (gm < 0.0) == (gb < 0.0) {
            tb = tm;
            gb = gm;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            ta = tm;
            ga = gm;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    tb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_output_reproduces_the_fifth_order_weights_at_the_end_of_the_step() {
        for (i, row) in P.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            let b = if i < 6 { B[i] } else { 0.0 };
            assert!((sum - b).abs() < 1e-14, "row {i}: {sum} vs {b}");
        }
    }

    #[test]
    fn next_after_moves_one_ulp() {
        assert!(next_after(1.0, 1.0) > 1.0);
        assert!(next_after(1.0, -1.0) < 1.0);
        assert!(next_after(-1.0, 1.0) > -1.0);
        assert!(next_after(0.0, -1.0) < 0.0);
    }
}
