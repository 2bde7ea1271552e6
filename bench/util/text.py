"""Small phrases the tables and the claims verdicts share."""

from __future__ import annotations

from collections.abc import Sequence


def seeds_text(seeds: Sequence[int | None]) -> str:
    """'seed 3', 'seeds 0-9' or, for other sets, 'seeds 1, 4, 7' (up to five) or '12 seeds'."""
    if len(seeds) == 1:
        return f"seed {seeds[0]}"
    numbers = [s for s in seeds if isinstance(s, int)]
    if len(numbers) == len(seeds) and numbers == list(range(numbers[0], numbers[0] + len(numbers))):
        return f"seeds {numbers[0]}-{numbers[-1]}"
    return "seeds " + ", ".join(map(str, seeds)) if len(seeds) <= 5 else f"{len(seeds)} seeds"
