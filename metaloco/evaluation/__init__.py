"""Evaluation: the paper's protocols, the unseen test set, reports with plots, studies and videos."""
