"""Statistics of the report: Student's t interval of a mean difference (paired or Welch) and the
Pareto front. Plain Python, no SciPy: the t quantile is found by bisection on the CDF, which is
Simpson's rule on the density (agrees with statistical tables to 8 digits)."""

import math

CONFIDENCE = 0.95


def student_t_cdf(t, df):
    """P(T <= t) for Student's t with df degrees of freedom, by Simpson's rule on the density."""
    if t < 0:
        return 1.0 - student_t_cdf(-t, df)
    log_c = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)

    def density(x):
        return math.exp(log_c - (df + 1) / 2 * math.log1p(x * x / df))

    n = 2000
    h = t / n
    s = density(0.0) + density(t)
    for i in range(1, n):
        s += (4 if i % 2 else 2) * density(i * h)
    return 0.5 + s * h / 3


def student_t_quantile(p, df):
    """The t with student_t_cdf(t, df) = p, p in (0.5, 1), by bisection."""
    low, high = 0.0, 1.0
    while student_t_cdf(high, df) < p:
        high *= 2
    for _ in range(60):
        mid = 0.5 * (low + high)
        if student_t_cdf(mid, df) < p:
            low = mid
        else:
            high = mid
    return 0.5 * (low + high)


def mean(values):
    return sum(values) / len(values)


def sample_variance(values):
    m = mean(values)
    return sum((v - m) ** 2 for v in values) / (len(values) - 1)


def difference_interval(off, on, paired):
    """Mean of off - on and its CONFIDENCE interval. paired: lists aligned by seed (t on the
    differences, n - 1 degrees of freedom); else Welch's unequal-variance t. None when too few."""
    if paired:
        d = [a - b for a, b in zip(off, on)]
        if len(d) < 2:
            return None
        m = mean(d)
        se = math.sqrt(sample_variance(d) / len(d))
        df = len(d) - 1
        method = f"paired t, {len(d)} seeds"
    else:
        if len(off) < 2 or len(on) < 2:
            return None
        m = mean(off) - mean(on)
        va, vb = sample_variance(off) / len(off), sample_variance(on) / len(on)
        se = math.sqrt(va + vb)
        df = (va + vb) ** 2 / ((va ** 2 / (len(off) - 1)) + (vb ** 2 / (len(on) - 1))) if se > 0 else len(off) + len(on) - 2
        method = f"Welch t, {len(off)} and {len(on)} runs"
    half = student_t_quantile(0.5 + CONFIDENCE / 2, df) * se if se > 0 else 0.0
    return {"mean_difference": m, "ci_low": m - half, "ci_high": m + half, "n": len(off), "method": method,
            "degenerate": se == 0}


def pareto_front(points):
    """Indices of the points (tuples, all minimised) that no other point dominates."""
    front = []
    for i, p in enumerate(points):
        dominated = any(all(q[k] <= p[k] for k in range(len(p))) and any(q[k] < p[k] for k in range(len(p)))
                        for j, q in enumerate(points) if j != i)
        if not dominated:
            front.append(i)
    return front
