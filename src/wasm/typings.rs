//! TypeScript declarations of the values that cross the boundary (appended to the
//! generated `riskstl.d.ts`), so the package's result types are real types, not `any`.
//!
//! Written by hand and checked against the values the package really produces:
//! `tests/e2e/typings.test.mjs` serialises every function's result and every kind of
//! thrown error into a TypeScript file typed with these declarations and compiles it with
//! `tsc --strict` (object literals: a field the declarations lack is an error, a
//! required field the value lacks is an error), and checks that `RiskstlError["kind"]`
//! is exactly the set of kinds thrown ([`super::convert::ERROR_KINDS`]).

use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_STL: &str = r#"
/** Which stage failed. */
export type RiskstlErrorKind =
  "parse" | "json" | "scenario" | "eval" | "risk" | "sim" | "cancelled" | "plot" | "input";

/** Thrown by every function on bad input (a plain object, not an Error instance). */
export interface RiskstlError {
  kind: RiskstlErrorKind;
  message: string;
  /** UTF-16 offsets into the text that was passed in; 1-based line and column. */
  span?: { start: number; end: number; line: number; column: number };
  /** Path of the offending scenario field (e.g. "agents[1].initial_state") or the name of
   * the offending argument. */
  field?: string;
}

/** A 64-bit seed: a number up to 2**53 - 1, beyond that its decimal digits. */
export type Seed = number | string;

/** Options of parse(); every field is optional. */
export interface ParseOptions {
  /** Sampling period: interval endpoints in time units are divided by it (default 1). */
  dt?: number;
  /** Allowed variable names in this order (unknown names are errors). */
  variables?: string[] | null;
  /** Maximum nesting depth (default 128). */
  max_depth?: number;
}

export interface PredicateInfo {
  text: string;
  negated: boolean;
  delta: number | null;
  origin: string | null;
}

export interface DefinitionInfo {
  name: string;
  delta: number | null;
  formula: string;
  /** Predicate occurrences in the body (nested definitions included). */
  predicates: number;
}

export interface ParsedSpec {
  variables: string[];
  dt: number;
  /** len(phi) in steps. */
  horizon: number;
  formula: string;
  nnf: string;
  definitions: DefinitionInfo[];
  predicates: PredicateInfo[];
}

/** A trace: column names and row-major samples (data[t * variables.length + i]). */
export interface TraceInput {
  variables: string[];
  data: number[];
}

export interface RobustnessResult {
  satisfied: boolean;
  /** Infinity / -Infinity when `true` / `false` alone decide the formula. */
  robustness: number;
  signal: number[];
}
"#;

#[wasm_bindgen(typescript_custom_section)]
const TS_SCENARIO: &str = r#"
/** "nominal" (Type 1) or "tightened" (Type 2: risk-tightened predicates, Lemma 1). */
export type ControllerKind = "nominal" | "tightened";

/** A bound pair [lower, upper]; null for an unbounded side. */
export type BoundPair = [number | null, number | null];

export interface MatrixDynamics {
  states: string[];
  inputs: string[];
  /** A, row-major (n rows of n entries). */
  a: number[][];
  /** B, row-major (n rows of m entries). */
  b: number[][];
}

export type Dynamics = "double-integrator-2d" | "single-integrator" | { matrices: MatrixDynamics };

export interface Agent {
  name?: string;
  dynamics: Dynamics;
  initial_state: number[];
  input_bounds?: BoundPair[] | null;
  state_bounds?: BoundPair[] | null;
  position?: [number, number];
}

export type Distribution = "gaussian" | "uniform" | { "student-t": { nu: number } };

export interface DisturbanceSpec {
  distribution: Distribution;
  variance?: number | null;
  states?: string[] | null;
  covariance?: number[][] | null;
  mean?: number[] | null;
}

export interface RiskBounds {
  default?: number | null;
  /** delta per `let` name (overrides a `[delta = ..]` annotation). */
  definitions?: Record<string, number>;
}

export type TighteningMethod = "dr-var" | "gauss-var" | "gauss-cvar" | "empirical";

export interface TighteningSpec {
  method?: TighteningMethod;
  /** Seconds after which margins stop growing (null: never). */
  saturate_after?: number | null;
  samples?: number;
}

export interface MpcSpec {
  horizon?: number | null;
  encoding?: "big-m" | "convex-hull";
}

export interface GoalSpec {
  states: string[];
  point: number[];
  weight: number;
  at?: number | null;
}

export interface CostSpec {
  input_l1?: number;
  goals?: GoalSpec[];
  input_quadratic?: number;
}

export interface BnbSettings {
  node_limit?: number;
  time_limit?: number;
  abs_gap?: number;
  rel_gap?: number;
  int_tol?: number;
  feas_tol?: number;
  presolve_passes?: number;
  propagation_passes?: number;
  heuristic_frequency?: number;
  dive_lps?: number;
  pump_rounds?: number;
  strong_candidates?: number;
  reliability?: number;
  lp_max_iter?: number;
  lp_tol?: number;
  lp_engine?: "auto" | "simplex" | "clarabel";
}

/** A closed-loop control problem (docs/scenario.md). Unknown fields are rejected. */
export interface Scenario {
  name: string;
  description?: string;
  model_step: number;
  control_period: number;
  agents: Agent[];
  disturbance?: DisturbanceSpec | null;
  formula: string;
  risk_bounds?: RiskBounds;
  tightening?: TighteningSpec;
  mpc?: MpcSpec;
  cost: CostSpec;
  solver?: BnbSettings;
  runs?: number;
  seed?: Seed;
}

export interface CheckInfo {
  name: string;
  delta: number;
}

export interface ScenarioSummary {
  variables: string[];
  /** The control period (the formula's sampling period). */
  dt: number;
  /** len(phi) in control steps. */
  horizon: number;
  runs: number;
  seed: Seed;
  definitions: DefinitionInfo[];
  predicates: PredicateInfo[];
  checks: CheckInfo[];
}

export interface MarginEntry {
  predicate: string;
  step: number;
  margin: number;
}

export interface Tightened {
  /** The deterministic formula with margins (the core's Formula tree). */
  formula: unknown;
  margins: MarginEntry[];
}

export type SolveStatus = "Optimal" | "Infeasible" | "Unbounded" | "LimitReached" | "NumericalTrouble";
export type Fallback = "relaxed-past" | "recovery" | "previous-plan" | "zero-input";

export interface StepRecord {
  t: number;
  status: SolveStatus | null;
  error?: string;
  fallback?: Fallback;
  solve_ms: number;
  nodes: number;
  warm_start: boolean;
  /** Step 0 was shared from another run (same initial state; not solved again). */
  reused: boolean;
  input: number[];
}

export interface RunResult {
  run: number;
  seed: Seed;
  controller: ControllerKind;
  satisfied: boolean;
  robustness: number;
  subformulas: Record<string, boolean>;
  violations: boolean[][];
  fallbacks: number;
  steps: StepRecord[];
  /** Realised states at the control steps 0..=len(phi). */
  states: number[][];
  /** Realised states at every model step. */
  fine_states: number[][];
}

export interface Summary {
  count: number;
  median: number;
  p95: number;
  max: number;
  mean: number;
}

export interface ViolationStat {
  delta: number;
  kind: "per-step" | "per-run";
  rate: number;
  ci: [number, number];
  step: number;
  mean_rate: number;
  checks: number;
  within_delta: boolean;
}

export interface MonteCarloReport {
  controller: ControllerKind;
  runs: number;
  satisfied: number;
  /** 95% Wilson interval of satisfied / runs. */
  satisfied_ci: [number, number];
  subformulas: Record<string, number>;
  subformulas_ci: Record<string, [number, number]>;
  violation_rate: Record<string, ViolationStat>;
  fallbacks: number;
  runs_with_fallback: number;
  /** Fallback steps per kind (kinds that did not occur are left out). */
  fallback_kinds: Partial<Record<Fallback, number>>;
  solve_ms: Summary;
  nodes: Summary;
  robustness: Summary;
}

/** The layout of the CLI's results.json. */
export interface ResultsSummary {
  nominal: MonteCarloReport;
  tightened: MonteCarloReport;
}
"#;
