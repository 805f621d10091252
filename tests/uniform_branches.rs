//! No shader branches on uniforms alone. Mesa 22's lavapipe folds the
//! uniforms that decide an `if`, a `switch` or a loop's end into the shader
//! and, with no cache, compiles it again at every bind: 4 to 8 LLVM compiles
//! a frame, 40-60 % slower DFSPH and about 6 MB a frame more memory in any
//! container off the origin, 2 compiles a frame in the window (issue 11,
//! BENCHMARKS.md). Such values are read from storage (`steer` in
//! `shaders/sph/common.wgsl`) or picked with `select`.
//!
//! The check walks naga's IR of every registered shader from its entry
//! points: an expression is constant (literals, constants, overrides),
//! uniform (built from uniform loads and constants, or a helper's argument
//! that a caller passed such a value) or varying (anything else). A
//! condition that is uniform is an error; in a loop's terminating `if` a
//! local variable counts as the loop's counter, so `i < params.n` is one.

use std::collections::HashSet;

use naga::{AddressSpace, Block, Expression, Function, Handle, Module, Statement};
use onde_engine::render::shaders as render_shaders;
use onde_sph::shaders;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
enum Class {
    Const,
    Uniform,
    Varying,
}

struct Checker<'m> {
    module: &'m Module,
    label: &'static str,
    visited: HashSet<(Handle<Function>, Vec<Class>)>,
    found: Vec<String>,
}

impl Checker<'_> {
    fn class(&self, f: &Function, args: &[Class], e: Handle<Expression>, counter: bool) -> Class {
        let of = |h: Handle<Expression>| self.class(f, args, h, counter);
        let all =
            |hs: &[Handle<Expression>]| hs.iter().map(|&h| of(h)).max().unwrap_or(Class::Const);
        match &f.expressions[e] {
            Expression::Literal(_)
            | Expression::Constant(_)
            | Expression::Override(_)
            | Expression::ZeroValue(_) => Class::Const,
            Expression::FunctionArgument(i) => args[*i as usize],
            Expression::GlobalVariable(g) => match self.module.global_variables[*g].space {
                AddressSpace::Uniform => Class::Uniform,
                _ => Class::Varying,
            },
            Expression::LocalVariable(_) if counter => Class::Const,
            Expression::Load { pointer } => of(*pointer),
            Expression::Access { base, index } => of(*base).max(of(*index)),
            Expression::AccessIndex { base, .. } => of(*base),
            Expression::Compose { components, .. } => all(components),
            Expression::Splat { value, .. } => of(*value),
            Expression::Swizzle { vector, .. } => of(*vector),
            Expression::Unary { expr, .. } => of(*expr),
            Expression::Binary { left, right, .. } => of(*left).max(of(*right)),
            Expression::Select {
                condition,
                accept,
                reject,
            } => all(&[*condition, *accept, *reject]),
            Expression::Relational { argument, .. } => of(*argument),
            Expression::Math {
                arg,
                arg1,
                arg2,
                arg3,
                ..
            } => {
                let rest: Vec<_> = [*arg1, *arg2, *arg3].into_iter().flatten().collect();
                of(*arg).max(all(&rest))
            }
            Expression::As { expr, .. } => of(*expr),
            _ => Class::Varying,
        }
    }

    fn function(&mut self, name: &str, handle: Option<Handle<Function>>, args: Vec<Class>) {
        let f = match handle {
            Some(h) => {
                if !self.visited.insert((h, args.clone())) {
                    return;
                }
                &self.module.functions[h]
            }
            None => {
                &self
                    .module
                    .entry_points
                    .iter()
                    .find(|ep| ep.name == name)
                    .unwrap()
                    .function
            }
        };
        let name = f.name.clone().unwrap_or_else(|| name.to_string());
        self.block(&name, f, &args, &f.body, false);
    }

    fn report(&mut self, name: &str, f: &Function, what: &str, e: Handle<Expression>) {
        self.found.push(format!(
            "{}: fn {name}: {what} reads only uniforms: {:?}",
            self.label, f.expressions[e]
        ));
    }

    fn block(&mut self, name: &str, f: &Function, args: &[Class], block: &Block, in_loop: bool) {
        let breaks = |b: &Block| b.iter().any(|s| matches!(s, Statement::Break));
        for statement in block.iter() {
            match statement {
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let counter = in_loop && (breaks(accept) || breaks(reject));
                    if self.class(f, args, *condition, counter) == Class::Uniform {
                        self.report(name, f, "an if", *condition);
                    }
                    self.block(name, f, args, accept, in_loop);
                    self.block(name, f, args, reject, in_loop);
                }
                Statement::Switch { selector, cases } => {
                    if self.class(f, args, *selector, false) == Class::Uniform {
                        self.report(name, f, "a switch", *selector);
                    }
                    for case in cases {
                        self.block(name, f, args, &case.body, in_loop);
                    }
                }
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                } => {
                    if let Some(c) = break_if
                        && self.class(f, args, *c, true) == Class::Uniform
                    {
                        self.report(name, f, "a loop's break if", *c);
                    }
                    self.block(name, f, args, body, true);
                    self.block(name, f, args, continuing, true);
                }
                Statement::Block(b) => self.block(name, f, args, b, in_loop),
                Statement::Call {
                    function,
                    arguments,
                    ..
                } => {
                    let classes = arguments
                        .iter()
                        .map(|&a| self.class(f, args, a, false))
                        .collect();
                    self.function(name, Some(*function), classes);
                }
                _ => {}
            }
        }
    }
}

fn branches_on_uniforms(label: &'static str, source: &str) -> Vec<String> {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{label}: {}", e.emit_to_string(source)));
    let mut checker = Checker {
        module: &module,
        label,
        visited: HashSet::new(),
        found: Vec::new(),
    };
    for ep in &module.entry_points {
        let args = vec![Class::Varying; ep.function.arguments.len()];
        checker.function(&ep.name, None, args);
    }
    checker.found
}

#[test]
fn no_shader_branches_on_uniforms_alone() {
    let mut found = Vec::new();
    for kernel in shaders::ALL.iter().chain(render_shaders::ALL) {
        found.extend(branches_on_uniforms(kernel.label, &kernel.composed()));
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The check finds each pattern that made lavapipe recompile.
#[test]
fn the_check_finds_the_patterns_that_recompiled() {
    let prelude = "struct P { n: u32, h: f32, mode: u32 }\n\
                   @group(0) @binding(0) var<uniform> p: P;\n\
                   @group(0) @binding(1) var<storage, read_write> out: array<f32>;\n";
    let cases = [
        // a helper called with a uniform: kernel_w(0.0, h)'s q < 1 test
        (
            "fn w(r: f32, h: f32) -> f32 { let q = r / h; if q < 1.0 { return 1.0; } return 0.0; }\n\
             @compute @workgroup_size(1) fn main() { out[0] = w(0.0, p.h); }",
            true,
        ),
        // a loop to a uniform count
        (
            "@compute @workgroup_size(1) fn main() { for (var c = 0u; c < p.n; c++) { out[c] = 1.0; } }",
            true,
        ),
        // a switch of modes on a uniform
        (
            "@compute @workgroup_size(1) fn main() { if p.mode == 1u { out[0] = 1.0; } }",
            true,
        ),
        // the same read per invocation, or picked by select: fine
        (
            "fn w(r: f32, h: f32) -> f32 { let q = r / h; if q < 1.0 { return 1.0; } return 0.0; }\n\
             @compute @workgroup_size(64) fn main(@builtin(global_invocation_id) g: vec3<u32>) {\n\
               if g.x >= p.n { return; }\n\
               out[g.x] = w(f32(g.x), p.h) + select(0.0, 1.0, p.mode == 1u);\n\
             }",
            false,
        ),
    ];
    for (body, flagged) in cases {
        let source = format!("{prelude}{body}");
        let found = branches_on_uniforms("case", &source);
        assert_eq!(!found.is_empty(), flagged, "{body}: {found:?}");
    }
}
