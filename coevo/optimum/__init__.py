"""The yardstick: the best trial fitness (eq 13) any behaviour set reaches under a config.

A behaviour's phenotype is its greedy activity table (eq 16), so a task has ``2 ** bits`` behaviour
sets, ``bits`` being the sum of its behaviours' states (lifting: 1 + 6 + 2 + 6 + 6 = 21, navigation
2 + 4 + 8 + 2 = 16). [`search`][coevo.optimum.stages.search] finds the best of them, exhaustively
when there are at most
``Procedure.exhaustive_limit`` sets, else among a uniform sample of ``Procedure.sample`` sets, in
four stages:

1. **screen**: every set on the same ``screen_trials`` lifetimes (common random numbers: the same
   world draws and search draws for every set). Sets that cannot behave differently are simulated
   once: with a fixed structure a set acts only through its *controller* (which behaviour controls
   at every joint percept), with a learned one through its percept masks; sets with the same
   controller (masks) form one class, found by a 128-bit hash and then checked exactly.
2. **refine**: the ``refine`` best classes of the screen on ``refine_trials`` fresh common
   lifetimes, ranked on those alone.
3. **select**: the ``top`` best of the refine stage on ``select_trials`` fresh common lifetimes; the
   winner is the best of this stage.
4. **confirm**: the winner, and the task's hand-designed set beside it, on fresh lifetimes (the same
   for both), in batches, until the standard error of the winner's mean is at most ``target_se``
   (or ``max_trials`` are spent). The reported value comes from these draws only, so it carries no
   winner's curse: it is an unbiased estimate of the chosen set's expected trial fitness.

With a fixed structure nothing is learned and the episodes of a trial are independent, so a trial
is simulated for its ``ga.fitness_episodes`` fitness episodes only (the expected fitness does not
depend on the lifetime's length). With a learned structure a trial is the whole lifetime of
``ga.episodes`` episodes, learning from V = 0 with the config's ``structure.*`` search, and the
fitness is its last ``ga.fitness_episodes`` episodes, as in a run.

Every stage draws from its own streams ``SeedSequence(seed, spawn_key=(1000, stage, stream))``
(``seed`` is the config's), apart from the runs' streams. The same config and procedure give the
same numbers with any number of threads.
"""

from coevo.exports import lazy

__getattr__, __dir__ = lazy(
    "coevo.optimum",
    {
        "Procedure": "procedure",
        "JSON_NAME": "procedure",
        "PARQUET_NAME": "procedure",
        "Optimum": "store",
        "search": "stages",
        "write": "store",
        "decode_set": "store",
        "identity": "store",
        "find_optimum": "store",
        "scan_optima": "store",
        "match_optimum": "store",
        "previous": "store",
    },
)
