"""Suite-wide settings: Hypothesis draws the same examples on every run, so a CI result never depends on the draw."""
from hypothesis import settings

settings.register_profile("deterministic", derandomize=True)
settings.load_profile("deterministic")


def pytest_collection_modifyitems(config, items) -> None:  # type: ignore[no-untyped-def]
    """Longest first: files holding a ``cluster`` test, then files holding a ``slow`` one, then the rest (each file's
    own order kept). With the Makefile's ``-n auto --dist loadfile --no-loadscope-reorder`` no long file is left
    for the end of a worker's queue."""
    def rank(item) -> int:  # type: ignore[no-untyped-def]
        return 0 if item.get_closest_marker("cluster") else 1 if item.get_closest_marker("slow") else 2

    files: dict[str, int] = {}
    for item in items:
        files[item.nodeid.split("::")[0]] = min(files.get(item.nodeid.split("::")[0], 2), rank(item))
    items.sort(key=lambda item: files[item.nodeid.split("::")[0]])
