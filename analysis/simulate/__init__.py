"""The simulate stage: protocol arithmetic, the scene, the engine adapters, progress.

``__all__`` is what the workflow's library (workflow/lib) takes from it, each name
loaded on first use (``analysis.common.facade``)."""

from analysis.common.facade import lazy_names

_PUBLIC = {
    **dict.fromkeys(("DT_REFUSE_FRACTION", "DT_WARN_FRACTION", "RunSpec", "chunk_bounds",
                     "chunk_span", "cycle_period", "engine_jobs", "hertz_contact_time",
                     "place_window", "protocol_steps", "writes_window"), "protocol"),
    "build_scene": "scene",
    **dict.fromkeys(("ENGINES", "EngineError", "adapter"), "engines"),
    **dict.fromkeys(("progress_record", "progress_table", "run_state"), "progress"),
}
__all__ = sorted(_PUBLIC)
__getattr__, __dir__ = lazy_names(__name__, _PUBLIC)
