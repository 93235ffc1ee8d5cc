"""Exercise 14 · comparing blunder indicators (Molnár 2.2.3.1.3, Table 2.6)."""
import math

import numpy as np

from numphot.distributions import norm_ppf
from numphot.experiments import layout_qvv, table_2_6, table_2_6_intervals, wilson_interval
from numphot.significance import baarda_delta0, minimal_detectable_blunder
from numphot.checks._core import Expect, Mistake, register

z = norm_ppf(0.975)


#: Task 1: the upper bound the interval of a rate of one quarter is to fall below
UPPER = 0.35


def _first_n(upper_of):
    """The smallest n = 4, 8, ... whose interval for k = n / 4 has an upper bound below UPPER."""
    return next(n for n in range(4, 10_000, 4) if upper_of(n // 4, n) < UPPER)


@register("14.1")
def _t1():
    wald = _first_n(lambda k, n: k / n + z * math.sqrt(k / n * (1 - k / n) / n))
    return {"n_below": Expect(_first_n(lambda k, n: wilson_interval(k, n, 0.95)[1]), "int", mistakes=(
        Mistake(wald, "that is the Wald interval p +- z sqrt(p(1-p)/n); use Wilson's formula."),
        Mistake(_first_n(lambda k, n: wilson_interval(k, n, 0.95)[1]) - 4, "the upper bound must fall below 35 %: the n before is not there yet."),
    ))}


@register("14.2")
def _t2():
    n = int(math.ceil(z**2 * 0.2 * 0.8 / 0.02**2))
    return {"n_needed": Expect(n, "int", mistakes=(
        Mistake(int(math.ceil(z**2 * 0.2 * 0.8 / 0.04**2)), "h is the half-width of the interval (2 points), not its full width."),
        Mistake(int(math.ceil(1.645**2 * 0.2 * 0.8 / 0.02**2)), "a 95 % two-sided interval needs z = 1.96, not the one-sided 1.645."),
        Mistake(int(math.ceil(z * 0.2 * 0.8 / 0.02**2)), "z enters squared."),
    ))}


@register("14.3")
def _t3():
    names, Q = layout_qvv("F1")
    names = list(names)
    top = np.argmax(np.abs(Q), axis=0)
    blamed = {names[j]: names[i] for j, i in enumerate(top) if i != j}
    top_signed = np.argmax(Q, axis=0)
    return {
        "blamed": Expect(blamed, "mapping", mistakes=(
            Mistake({v: k for k, v in blamed.items()}, "keys and values are swapped: map the blundered point to the point blamed."),
            Mistake({names[j]: names[i] for j, i in enumerate(top_signed) if i != j},
                    "take the absolute values of the column before looking for its largest entry."),
        )),
    }


@register("14.4")
def _t4():
    names, Q = layout_qvv("F1")
    names = list(names)
    d0 = baarda_delta0(0.001, 0.90)[1]
    mdb = minimal_detectable_blunder(Q, 0.01, alpha=0.001, beta=0.90)
    q = np.diag(Q)
    # a delta0 read from a normal table to three digits passes, and the mdb made from it
    return {
        "delta0": Expect(d0, rtol=2e-3, mistakes=(
            Mistake(norm_ppf(1 - 0.001) + norm_ppf(0.90), "the w-test is two-sided: use z of 1 - alpha/2."),
            Mistake(norm_ppf(1 - 0.001 / 2) + norm_ppf(0.10), "the power term is z of beta = 0.90 (positive), not of 1 - beta."),
            Mistake(baarda_delta0(0.001, 0.80)[1], "that is delta0 for a power of 80 % (the chapter's); the task asks for 90 %."),
        )),
        "mdb": Expect(mdb, "array", rtol=2e-3, mistakes=(
            Mistake(d0 * 0.01 / q, "divide by the square root of q_ii."),
            Mistake(d0 * 0.01 / np.sqrt(1 - q), "you used 1 - q_ii (the hat-matrix diagonal) instead of q_ii."),
        )),
        "weakest": Expect([nm for nm, m in zip(names, mdb, strict=True) if m > mdb.max() - 0.001], "names", mistakes=(
            Mistake([nm for nm, m in zip(names, mdb, strict=True) if m < mdb.min() + 0.001], "those are the strongest points (smallest mdb)."),
        )),
    }


@register("14.5")
def _t5():
    sizes = np.arange(3, 16)
    tab = table_2_6(layouts=("B",), blunders=sizes, trials=50, seed=1)
    hi = table_2_6_intervals(tab, trials=50)["B"]["max_abs_scaled"][1]
    ok = hi < 0.05
    safe = int(next(s for i, s in enumerate(sizes) if ok[i:].all()))
    first = int(next(s for i, s in enumerate(sizes) if ok[i]))
    mistakes = (Mistake(first, "that is the first size below 5 %, but the bound rises above 5 % again later: it must stay below."),) if first != safe else ()
    return {"safe_from": Expect(safe, "int", mistakes=mistakes)}
