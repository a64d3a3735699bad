"""sylva: vegetation detection and terrain classification for outdoor robots.

The C++ library through numpy arrays (the extension module sylva._sylva). Errors raise
sylva.Error with the text the CLI prints after "sylva: error: " ("<file or field>: <problem>").

    import sylva
    img = sylva.read_image(["002_image.png"], "cwfid")
    det = sylva.detector("spreading@params=data/params/spreading_cwfid.json")
    result = det.detect(img)          # {'mask': uint8 array, 'score': ..., 'info': {...}}
"""
from ._sylva import (  # noqa: F401  (re-exported API)
    CloudClassifier,
    Detector,
    Error,
    FrameDataset,
    FusionClassifier,
    MultispectralImage,
    StructureClassifier,
    __version__,
    detector,
    imread,
    index,
    read_cloud,
    read_image,
    read_labels,
    superpixels,
    synth_scene,
)

__all__ = [
    "CloudClassifier",
    "Detector",
    "Error",
    "FrameDataset",
    "FusionClassifier",
    "MultispectralImage",
    "StructureClassifier",
    "__version__",
    "detector",
    "imread",
    "index",
    "read_cloud",
    "read_image",
    "read_labels",
    "superpixels",
    "synth_scene",
]
