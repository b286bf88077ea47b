//! Rules, inference configuration and the inference engine.

use crate::MAX_OUTPUT_SETS;
use crate::aggregate::{Aggregate, OutputSpace};
use crate::error::{Allowed, FuzzyError};
use crate::variable::LinguisticVariable;

/// How the clauses of a multi-input antecedent are combined (fuzzy AND).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum AndOperator {
    /// `min(μ₁, μ₂, …)` (Zadeh).
    #[default]
    Min,
    /// `μ₁ · μ₂ · …` (algebraic product).
    Product,
}

/// How a rule's firing strength `w` shapes its consequent set `B`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Implication {
    /// Clipping, `min(w, μ_B(y))` (Mamdani).
    #[default]
    Min,
    /// Scaling, `w · μ_B(y)` (Larsen).
    Product,
}

impl Implication {
    /// The implied membership of a consequent value `mu_b` under strength `w`.
    #[inline]
    #[must_use]
    pub fn apply(self, w: f64, mu_b: f64) -> f64 {
        match self {
            Implication::Min => w.min(mu_b),
            Implication::Product => w * mu_b,
        }
    }
}

/// How the aggregated output set is turned into one number.
///
/// All three are computed exactly on the piecewise-linear aggregate (see
/// [`Aggregate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Defuzzifier {
    /// Centre of gravity `∫ y μ(y) dy / ∫ μ(y) dy`.
    #[default]
    Centroid,
    /// The abscissa that splits the area under μ in two equal halves (the
    /// midpoint of the set of such abscissae when μ vanishes on a gap there).
    Bisector,
    /// Mean of the abscissae where μ reaches its maximum: the midpoint of the
    /// plateau(s) when the maximum is attained on intervals, otherwise the mean
    /// of the isolated maximising points.
    MeanOfMaximum,
}

/// The operators of an [`Engine`] and the value it returns when no rule fires.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct InferenceConfig {
    /// Combination of the clauses of one antecedent.
    pub and: AndOperator,
    /// Implication operator.
    pub implication: Implication,
    /// Defuzzification method used by [`Engine::eval`].
    pub defuzzifier: Defuzzifier,
    /// Value returned by [`Engine::eval`] when the aggregated output set is
    /// empty (every firing strength is 0, e.g. for an input outside every
    /// input set or a NaN input). Must be finite; it need not lie in the
    /// output universe.
    pub fallback: f64,
}

impl InferenceConfig {
    /// Classic Mamdani: min AND, min implication, (max aggregation), centroid.
    #[must_use]
    pub fn mamdani(fallback: f64) -> Self {
        Self {
            and: AndOperator::Min,
            implication: Implication::Min,
            defuzzifier: Defuzzifier::Centroid,
            fallback,
        }
    }

    /// Product–max inference: product AND, product implication, (max
    /// aggregation), centroid.
    #[must_use]
    pub fn product_max(fallback: f64) -> Self {
        Self {
            and: AndOperator::Product,
            implication: Implication::Product,
            defuzzifier: Defuzzifier::Centroid,
            fallback,
        }
    }
}

/// One rule `IF x₁ is A₁ AND … AND x_N is A_N THEN y is B` of an
/// [`Engine<N>`](Engine), by set indices.
///
/// `antecedent[i]` is the index of the set of input variable `i`, or `None`
/// when the rule does not look at that input. The single-input case is
/// `Rule<1>`, built with [`Rule::siso`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rule<const N: usize> {
    /// Per input variable, the index of the set in the antecedent (`None`:
    /// input not used by this rule).
    pub antecedent: [Option<usize>; N],
    /// Index of the consequent set of the output variable.
    pub consequent: usize,
}

impl<const N: usize> Rule<N> {
    /// A rule from set indices.
    #[must_use]
    pub const fn new(antecedent: [Option<usize>; N], consequent: usize) -> Self {
        Self { antecedent, consequent }
    }

    /// A rule from set names, looked up in `inputs` and `output`.
    ///
    /// # Errors
    /// [`FuzzyError::UnknownSet`] for a name the variable does not have.
    pub fn by_name(
        inputs: &[LinguisticVariable; N],
        output: &LinguisticVariable,
        antecedent: [Option<&str>; N],
        consequent: &str,
    ) -> Result<Self, FuzzyError> {
        let mut idx = [None; N];
        for (i, name) in antecedent.iter().enumerate() {
            if let Some(name) = name {
                idx[i] = Some(inputs[i].index_of(name)?);
            }
        }
        Ok(Self { antecedent: idx, consequent: output.index_of(consequent)? })
    }
}

impl Rule<1> {
    /// `IF x is input_set THEN y is output_set`.
    #[must_use]
    pub const fn siso(input_set: usize, output_set: usize) -> Self {
        Self { antecedent: [Some(input_set)], consequent: output_set }
    }
}

/// A validated Mamdani fuzzy system with `N` inputs and one output.
///
/// Inference for an input vector `x`:
///
/// 1. firing strength of each rule: the [`AndOperator`] over its clauses
///    `μ_{A_i}(x_i)`;
/// 2. each rule implies `Implication::apply(w, μ_B(y))` on the output
///    universe;
/// 3. aggregation by `max` over the rules (rules sharing a consequent reduce
///    to the largest strength, which is exact for both implications);
/// 4. defuzzification of the piecewise-linear aggregate, exactly (see
///    [`Aggregate`]), with [`InferenceConfig::fallback`] when nothing fired.
///
/// Evaluation ([`Engine::eval`], [`Engine::infer`] and the methods of the
/// returned [`Aggregate`]) is infallible, never panics, never returns NaN
/// and does not allocate: all scratch space lives in fixed-size stack arrays
/// bounded by [`MAX_OUTPUT_SETS`] and [`MAX_BREAKPOINTS`](crate::MAX_BREAKPOINTS).
#[derive(Debug, Clone)]
pub struct Engine<const N: usize> {
    inputs: [LinguisticVariable; N],
    output: LinguisticVariable,
    rules: Vec<Rule<N>>,
    config: InferenceConfig,
    space: OutputSpace,
}

impl<const N: usize> Engine<N> {
    /// Builds and validates a fuzzy system.
    ///
    /// # Errors
    /// * [`FuzzyError::TooManyOutputSets`] when `output` has more than
    ///   [`MAX_OUTPUT_SETS`] sets;
    /// * [`FuzzyError::SetOutsideUniverse`] when an output set has no area
    ///   inside the output universe;
    /// * [`FuzzyError::NoRules`], [`FuzzyError::EmptyAntecedent`],
    ///   [`FuzzyError::SetIndexOutOfRange`] for a malformed rule base;
    /// * [`FuzzyError::InvalidParameter`] for a non-finite fallback.
    pub fn new(
        inputs: [LinguisticVariable; N],
        output: LinguisticVariable,
        rules: Vec<Rule<N>>,
        config: InferenceConfig,
    ) -> Result<Self, FuzzyError> {
        check_fallback(config.fallback)?;
        let count = output.sets().len();
        if count > MAX_OUTPUT_SETS {
            return Err(FuzzyError::TooManyOutputSets {
                variable: output.name().to_owned(),
                count,
                max: MAX_OUTPUT_SETS,
            });
        }
        let (lo, hi) = output.universe();
        for set in output.sets() {
            let (slo, shi) = set.membership().support();
            if !(slo < hi && shi > lo) {
                return Err(FuzzyError::SetOutsideUniverse {
                    variable: output.name().to_owned(),
                    set: set.name().to_owned(),
                    lo,
                    hi,
                });
            }
        }
        if rules.is_empty() {
            return Err(FuzzyError::NoRules);
        }
        for (r, rule) in rules.iter().enumerate() {
            if rule.antecedent.iter().all(Option::is_none) {
                return Err(FuzzyError::EmptyAntecedent { rule: r });
            }
            for (var, clause) in inputs.iter().zip(rule.antecedent) {
                if let Some(index) = clause {
                    check_index(r, var, index)?;
                }
            }
            check_index(r, &output, rule.consequent)?;
        }
        let space = OutputSpace::new(&output, config.implication);
        Ok(Self { inputs, output, rules, config, space })
    }

    /// The same system with another configuration (e.g. to compare
    /// implications or defuzzifiers).
    ///
    /// # Errors
    /// [`FuzzyError::InvalidParameter`] for a non-finite fallback.
    pub fn with_config(mut self, config: InferenceConfig) -> Result<Self, FuzzyError> {
        check_fallback(config.fallback)?;
        self.space = OutputSpace::new(&self.output, config.implication);
        self.config = config;
        Ok(self)
    }

    /// The input variables.
    #[must_use]
    pub fn inputs(&self) -> &[LinguisticVariable; N] {
        &self.inputs
    }

    /// The output variable.
    #[must_use]
    pub fn output(&self) -> &LinguisticVariable {
        &self.output
    }

    /// The rule base.
    #[must_use]
    pub fn rules(&self) -> &[Rule<N>] {
        &self.rules
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &InferenceConfig {
        &self.config
    }

    /// Fuzzifies `x`, fires the rules and aggregates: the aggregated output
    /// set, ready to be inspected or defuzzified. Does not allocate.
    #[must_use]
    pub fn infer(&self, x: [f64; N]) -> Aggregate<'_> {
        let mut strengths = [0.0; MAX_OUTPUT_SETS];
        for rule in &self.rules {
            let mut w = 1.0_f64;
            for (i, clause) in rule.antecedent.iter().enumerate() {
                if let Some(set) = *clause {
                    let m = self.inputs[i].sets()[set].mu(x[i]);
                    w = match self.config.and {
                        AndOperator::Min => w.min(m),
                        AndOperator::Product => w * m,
                    };
                }
            }
            let slot = &mut strengths[rule.consequent];
            if w > *slot {
                *slot = w;
            }
        }
        Aggregate::new(&self.space, strengths)
    }

    /// The crisp output for `x` with the configured defuzzifier, or the
    /// configured fallback when no rule fires. Does not allocate.
    #[must_use]
    pub fn eval(&self, x: [f64; N]) -> f64 {
        self.eval_with(x, self.config.defuzzifier)
    }

    /// As [`Engine::eval`] with the defuzzifier `defuzzifier`.
    #[must_use]
    pub fn eval_with(&self, x: [f64; N], defuzzifier: Defuzzifier) -> f64 {
        self.infer(x).defuzzify(defuzzifier).unwrap_or(self.config.fallback)
    }
}

impl Engine<1> {
    /// Builds a single-input single-output system from rules given as
    /// `(input set name, output set name)` pairs.
    ///
    /// # Errors
    /// [`FuzzyError::UnknownSet`] for a bad name, otherwise as [`Engine::new`].
    pub fn siso(
        input: LinguisticVariable,
        output: LinguisticVariable,
        rules: &[(&str, &str)],
        config: InferenceConfig,
    ) -> Result<Self, FuzzyError> {
        let rules = rules
            .iter()
            .map(|&(a, b)| Ok(Rule::siso(input.index_of(a)?, output.index_of(b)?)))
            .collect::<Result<Vec<_>, FuzzyError>>()?;
        Self::new([input], output, rules, config)
    }

    /// [`Engine::eval`] for a scalar input.
    #[inline]
    #[must_use]
    pub fn eval_scalar(&self, x: f64) -> f64 {
        self.eval([x])
    }
}

fn check_fallback(fallback: f64) -> Result<(), FuzzyError> {
    if fallback.is_finite() {
        Ok(())
    } else {
        Err(FuzzyError::InvalidParameter {
            param: "fallback",
            index: None,
            value: fallback,
            allowed: Allowed::Finite,
        })
    }
}

fn check_index(rule: usize, var: &LinguisticVariable, index: usize) -> Result<(), FuzzyError> {
    let count = var.sets().len();
    if index < count {
        Ok(())
    } else {
        Err(FuzzyError::SetIndexOutOfRange { rule, variable: var.name().to_owned(), index, count })
    }
}
