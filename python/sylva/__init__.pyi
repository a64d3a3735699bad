# Type stubs of the sylva Python module (python/src/sylva_module.cpp is the implementation).
from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

__version__: str

class Error(RuntimeError):
    """A sylva error: str(e) is "<file or field>: <problem>", as the CLI prints it."""

class MultispectralImage:
    @staticmethod
    def from_arrays(
        red: Optional[npt.ArrayLike] = None,
        green: Optional[npt.ArrayLike] = None,
        blue: Optional[npt.ArrayLike] = None,
        nir: Optional[npt.ArrayLike] = None,
        max: float = 255.0,
    ) -> "MultispectralImage": ...
    @property
    def shape(self) -> tuple[int, int]: ...
    @property
    def max(self) -> float: ...
    @property
    def bands(self) -> list[str]: ...
    def band(self, name: str) -> npt.NDArray[np.float32]: ...

def read_image(files: Sequence[_Path], layout: str) -> MultispectralImage: ...
def imread(file: _Path) -> npt.NDArray[Any]: ...
def index(image: MultispectralImage, name: str) -> npt.NDArray[np.float32]: ...

class Detector:
    @property
    def name(self) -> str: ...
    @property
    def parameters(self) -> dict[str, Any]: ...
    def detect(self, image: MultispectralImage) -> dict[str, Any]: ...

def detector(spec: str) -> Detector: ...
def superpixels(
    image: MultispectralImage, sigma: float = 0.5, k: float = 300.0, min_size: int = 100
) -> npt.NDArray[np.int32]: ...
def read_cloud(file: _Path) -> npt.NDArray[np.float32]: ...
def read_labels(file: _Path) -> npt.NDArray[np.uint32]: ...

class CloudClassifier:
    @staticmethod
    def load(path: _Path) -> "CloudClassifier": ...
    @property
    def method(self) -> str: ...
    @property
    def classes(self) -> list[str]: ...
    def classify(self, points: npt.ArrayLike) -> npt.NDArray[np.int32]: ...

StructureClassifier = CloudClassifier

def synth_scene(
    preset: str = "forest-trail",
    seed: int = 1,
    sensors: str = "camera,lidar",
    size: Sequence[int] = (640, 480),
) -> dict[str, Any]: ...

class FusionClassifier:
    @staticmethod
    def load(path: _Path) -> "FusionClassifier": ...
    def classify(
        self,
        image: MultispectralImage,
        points: npt.ArrayLike,
        camera_matrix: npt.ArrayLike,
        lidar_to_camera: npt.ArrayLike,
        distortion: npt.ArrayLike | None = None,
    ) -> dict[str, Any]: ...
