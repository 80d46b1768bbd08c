//! Shared driver for the algorithm tests: the in-test ask → fitness_batch → tell loop.
#![allow(dead_code)]

use ascent_moo::algo::{build, Algorithm, AlgorithmSpec, MoeadParams, Nsga2Params, TabuParams};
use ascent_shared::Problem;

/// Evaluates a batch; benchmark problems never fail on in-bounds vectors.
pub fn evaluate(p: &dyn Problem, xs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    p.fitness_batch(xs)
        .into_iter()
        .map(|r| r.expect("the algorithms keep decision vectors in bounds"))
        .collect()
}

/// One ask/evaluate/tell round.
pub fn step(a: &mut dyn Algorithm, p: &dyn Problem) {
    let xs = a.ask();
    let fs = evaluate(p, &xs);
    a.tell(fs).expect("well-formed fitness");
}

/// Runs until `gens` generations are complete (the initial population first).
pub fn run_to(a: &mut dyn Algorithm, p: &dyn Problem, gens: u64) {
    while a.evaluations() == 0 || a.generation() < gens {
        step(a, p);
    }
}

pub fn run(
    spec: &AlgorithmSpec,
    p: &dyn Problem,
    pop: usize,
    gens: u64,
    seed: u64,
) -> Box<dyn Algorithm> {
    let mut a = build(spec, p.bounds(), p.n_obj(), pop, seed).expect("valid spec");
    run_to(a.as_mut(), p, gens);
    a
}

pub fn front_f(a: &dyn Algorithm) -> Vec<Vec<f64>> {
    a.front().into_iter().map(|i| i.f).collect()
}

pub fn pop_f(a: &dyn Algorithm) -> Vec<Vec<f64>> {
    a.population().iter().map(|i| i.f.clone()).collect()
}

pub fn nsga2() -> AlgorithmSpec {
    AlgorithmSpec::Nsga2(Nsga2Params::default())
}
pub fn tabu() -> AlgorithmSpec {
    AlgorithmSpec::Nsga2Tabu(TabuParams::default())
}
pub fn reintro() -> AlgorithmSpec {
    AlgorithmSpec::Nsga2TabuReintro(TabuParams::default())
}
pub fn moead() -> AlgorithmSpec {
    AlgorithmSpec::Moead(MoeadParams::default())
}
pub fn moead_seq() -> AlgorithmSpec {
    AlgorithmSpec::MoeadSequential(MoeadParams::default())
}
pub fn all_specs() -> Vec<AlgorithmSpec> {
    vec![nsga2(), tabu(), reintro(), moead(), moead_seq()]
}
