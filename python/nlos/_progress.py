"""Progress reporting for render() and recon(): a callable, or a tqdm-like bar."""


class _BarAdapter:
    """Feeds a tqdm-like object (``update``, ``total``, optionally ``set_description``/``reset``)."""

    def __init__(self, bar):
        self.bar = bar
        self.label = None
        self.shown = 0

    def __call__(self, done, total, label):
        bar = self.bar
        if label != self.label:  # a new stage (e.g. the next Progress of the library)
            self.label = label
            self.shown = 0
            if hasattr(bar, "reset"):
                bar.reset(total=total)
            else:
                bar.total = total
            if hasattr(bar, "set_description"):
                bar.set_description(label)
        if done > self.shown:
            bar.update(done - self.shown)
            self.shown = done


def progress_callback(progress):
    """Normalise the ``progress`` argument: None, a callable ``(done, total, label)``, or a tqdm-like bar."""
    if progress is None:
        return None
    if hasattr(progress, "update") and not callable(progress):
        return _BarAdapter(progress)
    if hasattr(progress, "update") and hasattr(progress, "total"):  # tqdm objects are not callable, but be safe
        return _BarAdapter(progress)
    if callable(progress):
        return progress
    raise TypeError(f"progress must be a callable (done, total, label) or a tqdm-like object, got {type(progress).__name__}")
