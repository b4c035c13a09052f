"""The HTML report of one or more run folders (paper Figures 5 and 6, for this toolkit's runs)."""

from saytap_eval.report.page import write_report

__all__ = ["write_report"]
