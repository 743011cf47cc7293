"""Built-in priors; importing this package registers them."""
from revolt.priors import cooccurrence as _cooccurrence  # noqa: F401  (prior=cooccurrence)
from revolt.priors import revolt_prior as _revolt_prior  # noqa: F401  (prior=revolt)
from revolt.priors import uniform as _uniform  # noqa: F401  (prior=uniform)
