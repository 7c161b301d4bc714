"""Running one case: the run folder and its key (`rundir`), launching LIGGGHTS under a
profile (`launch`, `profile`), the log scan and status handlers (`logscan`, `status`), the
runner's three verbs (`runner`), the cache check (`reuse`), the frozen `RunResult`
(`result`), executors for many runs (`executor`) and `demcal check` (`diagnose`).

Owns: run folders (``runs/<key>/``). May import: measure, scene, case, physics, core.
See docs/architecture.md.
"""
