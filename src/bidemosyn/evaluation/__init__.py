"""Evaluation in the twin: ``twin eval`` and the paper's five failure types."""

from .failures import FAILURES, FailureTolerances
from .trials import Observation, Outcome, align_baseline, policy_predictor, run_trials, summary

__all__ = ["FAILURES", "FailureTolerances", "Observation", "Outcome", "align_baseline", "policy_predictor", "run_trials", "summary"]
