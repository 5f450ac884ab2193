//! A tape as data: its operations as a stream of `u32` words with a table of `f64` constants,
//! evaluated by one routine, [`eval_encoded`], that performs each operation as
//! [`Tape::eval`] does (the same arithmetic in the same order, so the same numbers bit for bit).
//!
//! The generated code holds a large tape of a rarely called method (`linearize_at`, the energy,
//! …) as such data, `const` arrays that rustc and LLVM only copy into the binary, instead of
//! tens of thousands of `let` statements compiled and optimized one by one; the hot path
//! (`accelerations`, and M(q) and f beside it) stays straight-line code.
//!
//! Encoding: an operand is one word, `tag << 30 | index` (tag 0 a constant of the table, 1 an
//! input of the symbol list, 2 the value of an earlier operation); an operation is a header
//! word `opcode | argument << 4` followed by its operands:
//!
//! ```text
//! Add  (0 | terms << 4)  constant, then per term: coefficient, operand
//! Mul  (1 | factors << 4) coefficient, then the factors
//! Powi (2) x, n (as the bits of an i32)      Recip (3) x      Sqrt (4) x
//! RecipSqrt (5) x      Powf (6) x, y      Func (7 | function << 4) x
//! ```
//!
//! where a constant or coefficient is the index of its value in the table.

// Coefficients are compared exactly with ±1 on purpose, as in `Tape::eval`.
#![allow(clippy::float_cmp)]

use super::node::Func;
use super::tape::{Op, Operand, Tape, add_scaled, scaled};
use rustc_hash::FxHashMap;

/// The functions by their number in the encoding.
const FUNCTIONS: [Func; 12] = [
    Func::Sin,
    Func::Cos,
    Func::Tan,
    Func::Asin,
    Func::Acos,
    Func::Atan,
    Func::Sinh,
    Func::Cosh,
    Func::Tanh,
    Func::Exp,
    Func::Ln,
    Func::Abs,
];

const INDEX_BITS: u32 = 30;
const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;

/// A tape encoded as data (see the module's documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct EncodedTape {
    /// The operations.
    pub code: Vec<u32>,
    /// The constants the code names, each once.
    pub constants: Vec<f64>,
    /// The roots, as operands.
    pub roots: Vec<u32>,
    /// The symbols (by index in the arena) the tape reads, in the order of its symbol list.
    pub symbols: Vec<usize>,
    /// The number of operations (values the evaluation keeps).
    pub operations: usize,
}

struct Encoder {
    code: Vec<u32>,
    constants: Vec<f64>,
    constant_at: FxHashMap<u64, u32>,
    symbols: Vec<usize>,
    symbol_at: FxHashMap<usize, u32>,
}

impl Encoder {
    fn constant(&mut self, c: f64) -> Option<u32> {
        let next = u32::try_from(self.constants.len()).ok()?;
        let at = *self.constant_at.entry(c.to_bits()).or_insert(next);
        if at == next {
            self.constants.push(c);
        }
        (at <= INDEX_MASK).then_some(at)
    }

    fn operand(&mut self, o: Operand) -> Option<u32> {
        let (tag, index) = match o {
            Operand::Const(c) => (0, self.constant(c)?),
            Operand::Symbol(s) => {
                let next = u32::try_from(self.symbols.len()).ok()?;
                let at = *self.symbol_at.entry(s).or_insert(next);
                if at == next {
                    self.symbols.push(s);
                }
                (1, at)
            }
            Operand::Slot(k) => (2, u32::try_from(k).ok()?),
        };
        (index <= INDEX_MASK).then_some(tag << INDEX_BITS | index)
    }

    fn header(&mut self, opcode: u32, argument: usize) -> Option<()> {
        let argument = u32::try_from(argument).ok().filter(|&a| a < 1 << 28)?;
        self.code.push(opcode | argument << 4);
        Some(())
    }

    fn op(&mut self, op: &Op) -> Option<()> {
        match op {
            Op::Add(constant, terms) => {
                self.header(0, terms.len())?;
                let c = self.constant(*constant)?;
                self.code.push(c);
                for &(coefficient, x) in terms {
                    let c = self.constant(coefficient)?;
                    let x = self.operand(x)?;
                    self.code.extend([c, x]);
                }
            }
            Op::Mul(coefficient, factors) => {
                self.header(1, factors.len())?;
                let c = self.constant(*coefficient)?;
                self.code.push(c);
                for &x in factors {
                    let x = self.operand(x)?;
                    self.code.push(x);
                }
            }
            Op::Powi(x, n) => {
                self.header(2, 0)?;
                let x = self.operand(*x)?;
                self.code.extend([x, u32::from_ne_bytes(n.to_ne_bytes())]);
            }
            Op::Recip(x) | Op::Sqrt(x) | Op::RecipSqrt(x) => {
                let opcode = match op {
                    Op::Recip(_) => 3,
                    Op::Sqrt(_) => 4,
                    _ => 5,
                };
                self.header(opcode, 0)?;
                let x = self.operand(*x)?;
                self.code.push(x);
            }
            Op::Powf(x, y) => {
                self.header(6, 0)?;
                let (x, y) = (self.operand(*x)?, self.operand(*y)?);
                self.code.extend([x, y]);
            }
            Op::Func(f, x) => {
                let number = FUNCTIONS.iter().position(|g| g == f)?;
                self.header(7, number)?;
                let x = self.operand(*x)?;
                self.code.push(x);
            }
        }
        Some(())
    }
}

impl Tape {
    /// The tape as data; `None` when it does not fit the encoding (2³⁰ operations, constants
    /// or symbols).
    pub fn encode(&self) -> Option<EncodedTape> {
        let mut e = Encoder {
            code: Vec::new(),
            constants: Vec::new(),
            constant_at: FxHashMap::default(),
            symbols: Vec::new(),
            symbol_at: FxHashMap::default(),
        };
        for op in self.operations() {
            e.op(op)?;
        }
        let roots = self
            .root_operands()
            .iter()
            .map(|&r| e.operand(r))
            .collect::<Option<Vec<u32>>>()?;
        Some(EncodedTape {
            code: e.code,
            constants: e.constants,
            roots,
            symbols: e.symbols,
            operations: self.len(),
        })
    }
}

impl EncodedTape {
    /// The code as bytes, each word little-endian: what the generated code holds.
    pub fn code_bytes(&self) -> Vec<u8> {
        self.code.iter().flat_map(|w| w.to_le_bytes()).collect()
    }
    /// The constants as bytes, each value's bits little-endian.
    pub fn constant_bytes(&self) -> Vec<u8> {
        self.constants
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect()
    }
    /// The roots as bytes, each word little-endian.
    pub fn root_bytes(&self) -> Vec<u8> {
        self.roots.iter().flat_map(|w| w.to_le_bytes()).collect()
    }
}

fn words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

/// Evaluates an encoded tape given as the bytes of [`EncodedTape::code_bytes`],
/// [`EncodedTape::constant_bytes`] and [`EncodedTape::root_bytes`], at `symbols` (the values
/// of its symbol list), writing root `k` to `out[k]`. Each operation is computed as
/// [`Tape::eval`] computes it.
///
/// # Panics
/// Only on bytes that [`Tape::encode`] did not write (an index out of its tables).
pub fn eval_encoded(code: &[u8], constants: &[u8], roots: &[u8], symbols: &[f64], out: &mut [f64]) {
    let code = words(code);
    let constants: Vec<f64> = constants
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
        .collect();
    let roots = words(roots);
    let mut values: Vec<f64> = Vec::with_capacity(code.len() / 3);
    let get = |word: u32, values: &[f64]| -> f64 {
        let index = (word & INDEX_MASK) as usize;
        match word >> INDEX_BITS {
            0 => constants[index],
            1 => symbols.get(index).copied().unwrap_or(f64::NAN),
            _ => values[index],
        }
    };
    let mut at = 0;
    while at < code.len() {
        let (opcode, argument) = (code[at] & 15, (code[at] >> 4) as usize);
        at += 1;
        let v = match opcode {
            0 => {
                let constant = constants[code[at] as usize];
                at += 1;
                let terms = &code[at..at + 2 * argument];
                at += 2 * argument;
                let mut pairs = terms.chunks_exact(2);
                let mut acc = if constant == 0.0 {
                    match pairs.next() {
                        Some(p) => scaled(constants[p[0] as usize], get(p[1], &values)),
                        None => 0.0,
                    }
                } else {
                    constant
                };
                for p in pairs {
                    acc = add_scaled(acc, constants[p[0] as usize], get(p[1], &values));
                }
                acc
            }
            1 => {
                let coefficient = constants[code[at] as usize];
                at += 1;
                let factors = &code[at..at + argument];
                at += argument;
                let mut iter = factors.iter();
                let mut acc = match iter.next() {
                    Some(&x) => get(x, &values),
                    None => 1.0,
                };
                for &x in iter {
                    acc *= get(x, &values);
                }
                scaled(coefficient, acc)
            }
            2 => {
                let x = get(code[at], &values);
                let n = i32::from_ne_bytes(code[at + 1].to_ne_bytes());
                at += 2;
                x.powi(n)
            }
            3..=5 => {
                let x = get(code[at], &values);
                at += 1;
                match opcode {
                    3 => 1.0 / x,
                    4 => x.sqrt(),
                    _ => 1.0 / x.sqrt(),
                }
            }
            6 => {
                let (x, y) = (get(code[at], &values), get(code[at + 1], &values));
                at += 2;
                x.powf(y)
            }
            _ => {
                let x = get(code[at], &values);
                at += 1;
                FUNCTIONS[argument].apply(x)
            }
        };
        values.push(v);
    }
    for (o, &r) in out.iter_mut().zip(&roots) {
        *o = get(r, &values);
    }
}
