//! Differential test at the IR level: random well-typed IR programs (with
//! divergent `if`s, kept and unrolled loops, noise, cellular noise and its
//! periodic form, controlled fractals, splines, int wrapping,
//! division by zero, NaN and huge inputs) run through
//!
//! 1. the scalar IR interpreter on the unoptimised program (the oracle),
//! 2. the batched VM on the optimised, specialised program, in f64,
//!
//! and must agree bit for bit (NaN matching NaN) in f64. In f32 the VM must
//! match the f32 interpreter of the same optimised program bit for bit.

use proptest::prelude::*;
use texl::ir::interp::interpret;
use texl::ir::specialise::Specialisation;
use texl::ir::{
    BinaryOp, Builder, Constant, Function, GlobalLane, Op, OutputInfo, ScalarType, ScreenAxis,
    UnaryOp, ValueId, autodiff, footprint,
};
use texl::lanes::Intrinsic;
use texl::vm::{CompiledTexture, GlobalSlices};

/// A small deterministic generator (SplitMix64) driven by proptest's seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

struct Generator<'a, 'f> {
    rng: &'a mut Rng,
    b: Builder<'f>,
    floats: Vec<Vec<ValueId>>,
    ints: Vec<Vec<ValueId>>,
    bools: Vec<Vec<ValueId>>,
    float_vars: Vec<ValueId>,
    int_vars: Vec<ValueId>,
    loops: usize,
}

impl Generator<'_, '_> {
    fn pick(&mut self, ty: ScalarType) -> ValueId {
        let pools = match ty {
            ScalarType::Float => &self.floats,
            ScalarType::Int => &self.ints,
            ScalarType::Bool => &self.bools,
        };
        let all: Vec<ValueId> = pools.iter().flatten().copied().collect();
        let vars: &[ValueId] = match ty {
            ScalarType::Float => &self.float_vars,
            ScalarType::Int => &self.int_vars,
            ScalarType::Bool => &[],
        };
        let total = all.len() + vars.len();
        let k = self.rng.below(total);
        if k < all.len() {
            all[k]
        } else {
            vars[k - all.len()]
        }
    }

    fn push(&mut self, ty: ScalarType, v: ValueId) {
        let pools = match ty {
            ScalarType::Float => &mut self.floats,
            ScalarType::Int => &mut self.ints,
            ScalarType::Bool => &mut self.bools,
        };
        pools.last_mut().expect("scope").push(v);
    }

    fn open_scope(&mut self) {
        self.floats.push(Vec::new());
        self.ints.push(Vec::new());
        self.bools.push(Vec::new());
    }

    fn close_scope(&mut self) {
        self.floats.pop();
        self.ints.pop();
        self.bools.pop();
    }

    fn float_constant(&mut self) -> f64 {
        const SPECIAL: [f64; 10] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2.0,
            1e30,
            -1e-30,
            f64::NAN,
            f64::INFINITY,
        ];
        if self.rng.below(3) == 0 {
            SPECIAL[self.rng.below(SPECIAL.len())]
        } else {
            (self.rng.next() % 2001) as f64 / 100.0 - 10.0
        }
    }

    fn step(&mut self, depth: usize) {
        use Intrinsic::*;
        match self.rng.below(16) {
            0 => {
                let c = self.float_constant();
                let v = self.b.const_f(c);
                self.push(ScalarType::Float, v);
            }
            1..=3 => {
                let ops = [
                    BinaryOp::AddF,
                    BinaryOp::SubF,
                    BinaryOp::MulF,
                    BinaryOp::DivF,
                ];
                let op = ops[self.rng.below(4)];
                let (x, y) = (self.pick(ScalarType::Float), self.pick(ScalarType::Float));
                let v = self.b.binary(op, x, y);
                self.push(ScalarType::Float, v);
            }
            4 | 5 => {
                let functions = [
                    Sin, Cos, Tan, Asin, Acos, Atan, Sqrt, Exp, Log, Abs, Floor, Ceil, Fract, Sign,
                    Atan2, Pow, Mod, Min, Max, Step, Clamp, Mix, Smoothstep,
                ];
                let f = functions[self.rng.below(functions.len())];
                let args = (0..f.arity())
                    .map(|_| self.pick(ScalarType::Float))
                    .collect();
                let v = self.b.call(f, args);
                self.push(ScalarType::Float, v);
            }
            6 => {
                let kind = self.rng.below(8);
                let p: Vec<ValueId> = (0..3).map(|_| self.pick(ScalarType::Float)).collect();
                let v = match kind {
                    0 => self.b.call(Noise3, p),
                    1 => {
                        let octaves = 1 + self.rng.below(3) as u32;
                        self.b.call(Turbulence3 { octaves }, p)
                    }
                    2 => {
                        let fp = footprint::point_footprint(&mut self.b, &p);
                        let mut args = p;
                        args.push(fp);
                        self.b.call(Turbulence3Band { max_octaves: 4 }, args)
                    }
                    3 => {
                        let t = self.pick(ScalarType::Float);
                        let mut args = p;
                        args.push(t);
                        self.b.call(Noise4, args)
                    }
                    // Dx/Dy of any float so far (`autodiff::screen_derivatives`).
                    4 => {
                        let axis = [ScreenAxis::X, ScreenAxis::Y][self.rng.below(2)];
                        self.b
                            .def(ScalarType::Float, Op::ScreenDerivative(axis, p[0]))
                    }
                    5 => {
                        // Cellular noise, plain or periodic, any metric and
                        // distance feature: 3D takes the batch kernels.
                        let dims = 2 + self.rng.below(3) as u8;
                        let periodic = self.rng.below(2) == 0;
                        let metric = texl::noise::CellMetric::ALL[self.rng.below(3)];
                        let feature = [
                            texl::noise::CellFeature::F1,
                            texl::noise::CellFeature::F2,
                            texl::noise::CellFeature::Edge,
                            texl::noise::CellFeature::Id,
                        ][self.rng.below(4)];
                        let f = Cellular {
                            dims,
                            metric,
                            feature,
                            periodic,
                        };
                        let args = (0..f.arity())
                            .map(|_| self.pick(ScalarType::Float))
                            .collect();
                        self.b.call(f, args)
                    }
                    6 => {
                        let kind = [
                            texl::noise::FractalKind::Ridged,
                            texl::noise::FractalKind::Turbulence,
                        ][self.rng.below(2)];
                        let f = ControlledFractal { kind };
                        let args = (0..f.arity())
                            .map(|_| self.pick(ScalarType::Float))
                            .collect();
                        self.b.call(f, args)
                    }
                    _ => {
                        let knots = 2 + self.rng.below(4) as u32;
                        let mut args = vec![p[0]];
                        args.extend((0..knots).map(|_| self.pick(ScalarType::Float)));
                        self.b.call(Spline { knots }, args)
                    }
                };
                self.push(ScalarType::Float, v);
            }
            7 => {
                let ops = [
                    BinaryOp::LtF,
                    BinaryOp::LeF,
                    BinaryOp::GtF,
                    BinaryOp::GeF,
                    BinaryOp::EqF,
                    BinaryOp::NeF,
                ];
                let op = ops[self.rng.below(ops.len())];
                let (x, y) = (self.pick(ScalarType::Float), self.pick(ScalarType::Float));
                let v = self.b.binary(op, x, y);
                self.push(ScalarType::Bool, v);
            }
            8 => {
                let x = self.pick(ScalarType::Float);
                let v = self.b.unary(UnaryOp::FloatToInt, x);
                self.push(ScalarType::Int, v);
                let ops = [
                    BinaryOp::AddI,
                    BinaryOp::SubI,
                    BinaryOp::MulI,
                    BinaryOp::DivI,
                    BinaryOp::RemI,
                ];
                let op = ops[self.rng.below(ops.len())];
                let y = self.pick(ScalarType::Int);
                let w = self.b.binary(op, v, y);
                self.push(ScalarType::Int, w);
                let back = self.b.unary(UnaryOp::IntToFloat, w);
                self.push(ScalarType::Float, back);
                // A constant-table read at an int index, far outside the
                // table as often as inside (clamped): floats and ints.
                let index = self.pick(ScalarType::Int);
                let len = 1 + self.rng.below(5);
                let floats: Vec<Constant> = (0..len)
                    .map(|_| Constant::Float(self.float_constant()))
                    .collect();
                let read = self.b.def(
                    ScalarType::Float,
                    Op::Gather {
                        table: floats.into(),
                        index,
                    },
                );
                self.push(ScalarType::Float, read);
                let ints: Vec<Constant> = (0..len)
                    .map(|_| Constant::Int(self.rng.next() as i32))
                    .collect();
                let read = self.b.def(
                    ScalarType::Int,
                    Op::Gather {
                        table: ints.into(),
                        index,
                    },
                );
                self.push(ScalarType::Int, read);
            }
            9 => {
                let c = self.pick(ScalarType::Bool);
                let (x, y) = (self.pick(ScalarType::Float), self.pick(ScalarType::Float));
                let v = self.b.select(c, x, y);
                self.push(ScalarType::Float, v);
            }
            10 | 11 => {
                let var = self.float_vars[self.rng.below(self.float_vars.len())];
                let x = self.pick(ScalarType::Float);
                self.b.assign(var, Op::Copy(x));
            }
            12 | 13 if depth < 2 => {
                let c = self.pick(ScalarType::Bool);
                self.b.begin_region();
                self.open_scope();
                for _ in 0..1 + self.rng.below(4) {
                    self.step(depth + 1);
                }
                self.close_scope();
                self.b.begin_region();
                self.open_scope();
                for _ in 0..self.rng.below(4) {
                    self.step(depth + 1);
                }
                self.close_scope();
                self.b.end_if(c);
            }
            14 | 15 if depth < 2 && self.loops < 2 => {
                self.loops += 1;
                let counter = self
                    .b
                    .function
                    .new_variable(ScalarType::Int, Some("i".into()));
                let start = self.b.const_i(self.rng.below(3) as i32 - 1);
                let end = if self.rng.below(2) == 0 {
                    self.b.const_i(self.rng.below(6) as i32)
                } else {
                    // A data-dependent bound in [-4, 4]: lanes diverge.
                    let x = self.pick(ScalarType::Float);
                    let i = self.b.unary(UnaryOp::FloatToInt, x);
                    let five = self.b.const_i(5);
                    self.b.binary(BinaryOp::RemI, i, five)
                };
                self.b.begin_region();
                self.open_scope();
                self.int_vars.push(counter);
                for _ in 0..1 + self.rng.below(4) {
                    self.step(depth + 1);
                }
                self.int_vars.pop();
                self.close_scope();
                self.b.end_for(counter, start, end, 1);
            }
            _ => {
                let x = self.pick(ScalarType::Float);
                let v = self.b.unary(UnaryOp::NegF, x);
                self.push(ScalarType::Float, v);
            }
        }
    }
}

fn generate(seed: u64) -> Function {
    let mut rng = Rng(seed);
    let mut function = Function::new("random");
    let float_vars: Vec<ValueId> = (0..2)
        .map(|k| function.new_variable(ScalarType::Float, Some(format!("v{k}"))))
        .collect();
    let mut g = Generator {
        rng: &mut rng,
        b: Builder::new(&mut function),
        floats: vec![Vec::new()],
        ints: vec![Vec::new()],
        bools: vec![Vec::new()],
        float_vars: float_vars.clone(),
        int_vars: Vec::new(),
        loops: 0,
    };
    for lane in [
        GlobalLane::Px,
        GlobalLane::Py,
        GlobalLane::Pz,
        GlobalLane::Time,
    ] {
        let v = g.b.global(lane);
        g.push(ScalarType::Float, v);
    }
    for &var in &float_vars {
        let x = g.floats[0][g.rng.below(4)];
        g.b.assign(var, Op::Copy(x));
    }
    let zero = g.b.const_i(0);
    g.push(ScalarType::Int, zero);
    let yes = g.b.const_b(true);
    g.push(ScalarType::Bool, yes);
    for _ in 0..12 {
        g.step(0);
    }
    let mut lanes: Vec<ValueId> = g.floats[0].iter().rev().take(3).copied().collect();
    lanes.extend(&float_vars);
    g.b.finish();
    function.outputs.push(OutputInfo {
        name: String::new(),
        type_name: "float".into(),
        lanes,
    });
    function
}

fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

fn input_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -20.0f64..20.0,
        1 => Just(f64::NAN),
        1 => prop_oneof![Just(1e15), Just(-1e15), Just(0.0), Just(-0.0), Just(f64::INFINITY)],
    ]
}

const SAMPLES: usize = 40;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn vm_agrees_with_the_ir_interpreter(
        seed in any::<u64>(),
        inputs in proptest::collection::vec((input_value(), input_value(), input_value(), input_value()), SAMPLES),
    ) {
        let mut oracle_ir = generate(seed);
        texl::ir::validate::validate(&oracle_ir).map_err(TestCaseError::fail)?;
        footprint::propagate(&mut oracle_ir);
        autodiff::screen_derivatives(&mut oracle_ir);
        texl::ir::validate::validate(&oracle_ir).map_err(TestCaseError::fail)?;

        let texture = CompiledTexture::from_ir(generate(seed));
        texl::ir::validate::validate(texture.ir()).map_err(|e| TestCaseError::fail(format!("after passes: {e}")))?;
        let program = texture.specialise(&Specialisation::default()).expect("no parameters");

        let xs: Vec<f64> = inputs.iter().map(|s| s.0).collect();
        let ys: Vec<f64> = inputs.iter().map(|s| s.1).collect();
        let zs: Vec<f64> = inputs.iter().map(|s| s.2).collect();
        let ts: Vec<f64> = inputs.iter().map(|s| s.3).collect();
        let fps: Vec<f64> = inputs.iter().map(|s| s.0.abs() * 1e-3).collect();
        // Screen differentials (dPdx, dPdy) derived from the inputs.
        let dpdx: Vec<f64> = inputs.iter().map(|s| s.1 * 0.01).collect();
        let dpdy: Vec<f64> = inputs.iter().map(|s| s.3 * -0.02).collect();
        let globals = GlobalSlices {
            p: [&xs, &ys, &zs], time: &ts, footprint: &fps,
            dpdx: [&dpdx, &[], &dpdy], dpdy: [&[], &dpdy, &dpdx],
            ..GlobalSlices::empty(SAMPLES)
        };
        let n_out = program.output_lane_count();
        let mut out = vec![vec![0.0f64; SAMPLES]; n_out];
        let mut scratch = program.new_scratch::<f64, 8>();
        let mut slices: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
        program.evaluate(&mut scratch, &globals, &mut slices).expect("small loops");

        for s in 0..SAMPLES {
            let g = texl::ir::interp::globals_from(&[
                (GlobalLane::Px, xs[s]), (GlobalLane::Py, ys[s]), (GlobalLane::Pz, zs[s]),
                (GlobalLane::Time, ts[s]), (GlobalLane::Footprint, fps[s]),
                (GlobalLane::DPdxX, dpdx[s]), (GlobalLane::DPdxZ, dpdy[s]),
                (GlobalLane::DPdyY, dpdy[s]), (GlobalLane::DPdyZ, dpdx[s]),
            ]);
            let expected = interpret::<f64>(&oracle_ir, &g, &[]).expect("small loops");
            for k in 0..n_out {
                prop_assert!(same(out[k][s], expected[k]),
                    "sample {s} lane {k}: vm {} vs oracle {}\n{}", out[k][s], expected[k],
                    texl::ir::print::print_function(&oracle_ir));
            }
        }

        // f32: the VM equals the f32 interpretation of the same optimised IR.
        let mut scratch32 = program.new_scratch::<f32, 16>();
        let narrow = |v: &[f64]| -> Vec<f32> { v.iter().map(|&x| x as f32).collect() };
        let (x32, y32, z32, t32, f32s) = (narrow(&xs), narrow(&ys), narrow(&zs), narrow(&ts), narrow(&fps));
        let (dx32, dy32) = (narrow(&dpdx), narrow(&dpdy));
        let globals32 = GlobalSlices {
            p: [&x32, &y32, &z32], time: &t32, footprint: &f32s,
            dpdx: [&dx32, &[], &dy32], dpdy: [&[], &dy32, &dx32],
            ..GlobalSlices::empty(SAMPLES)
        };
        let mut out32 = vec![vec![0.0f32; SAMPLES]; n_out];
        let mut slices32: Vec<&mut [f32]> = out32.iter_mut().map(|v| v.as_mut_slice()).collect();
        program.evaluate(&mut scratch32, &globals32, &mut slices32).expect("small loops");
        let mut specialised = texture.ir().clone();
        texl::ir::specialise::specialise(&mut specialised, &Specialisation::default()).expect("no params");
        for s in 0..SAMPLES {
            let g = texl::ir::interp::globals_from(&[
                (GlobalLane::Px, x32[s]), (GlobalLane::Py, y32[s]), (GlobalLane::Pz, z32[s]),
                (GlobalLane::Time, t32[s]), (GlobalLane::Footprint, f32s[s]),
                (GlobalLane::DPdxX, dx32[s]), (GlobalLane::DPdxZ, dy32[s]),
                (GlobalLane::DPdyY, dy32[s]), (GlobalLane::DPdyZ, dx32[s]),
            ]);
            let expected = interpret::<f32>(&specialised, &g, &[]).expect("small loops");
            for k in 0..n_out {
                prop_assert!(same(out32[k][s] as f64, expected[k] as f64),
                    "f32 sample {s} lane {k}: vm {} vs interp {}", out32[k][s], expected[k]);
            }
        }
    }
}

#[test]
fn constants_never_reach_the_vm_as_instructions() {
    let mut function = Function::new("t");
    let mut b = Builder::new(&mut function);
    let x = b.const_f(3.0);
    let y = b.call(Intrinsic::Sqrt, vec![x]);
    b.finish();
    function.outputs.push(OutputInfo {
        name: String::new(),
        type_name: "float".into(),
        lanes: vec![y],
    });
    let program = CompiledTexture::from_ir(function)
        .specialise(&Specialisation::default())
        .unwrap();
    assert_eq!(program.code().instructions.len(), 0);
    assert_eq!(
        program.code().constants,
        vec![(texl::vm::emit::Reg::F(0), Constant::Float(3f64.sqrt()))]
    );
}
