"""One package per ``stimulusType``, each defining its ``PLUGIN`` (``stimuli.types.plugin``)."""
