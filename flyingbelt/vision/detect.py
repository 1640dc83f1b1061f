"""People detectors. ``BackgroundSubtraction`` (the default: no weights), ``HogPeople``
(OpenCV's HOG, needs an OpenCV 4.x build), ``Yolo`` (ultralytics, an optional AGPL extra, with
a local weights file only)."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Detection:
    x: float  # centroid [px]
    y: float
    w: float  # box [px]
    h: float
    score: float = 1.0


class BackgroundSubtraction:
    """MOG2 on the brightness-normalised frame (a global lighting change is not motion), then
    morphology and contours. ``learning_rate`` is low so that someone standing still for a
    minute stays foreground."""

    def __init__(self, min_area_px: int = 60, learning_rate: float = 2e-4,
                 warmup_frames: int = 20) -> None:
        self.mog = cv2.createBackgroundSubtractorMOG2(history=5000, varThreshold=25,
                                                      detectShadows=True)
        self.min_area, self.rate, self.warmup = min_area_px, learning_rate, warmup_frames
        self.kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (5, 5))
        self.n = 0

    def detect(self, frame: np.ndarray) -> list[Detection]:
        # colour, not grey: on a grey image MOG2 takes every darker object for a shadow
        gain = 128.0 / max(float(np.median(frame)), 1.0)
        norm = cv2.convertScaleAbs(frame, alpha=gain)
        rate = 0.2 if self.n < self.warmup else self.rate
        mask = self.mog.apply(norm, learningRate=rate)
        self.n += 1
        if self.n <= self.warmup:
            return []
        mask = np.where(mask == 255, 255, 0).astype(np.uint8)  # 127 = shadow
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, self.kernel)
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, self.kernel, iterations=2)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        out = []
        for c in contours:
            area = cv2.contourArea(c)
            if area < self.min_area:
                continue
            _, _, w, h = cv2.boundingRect(c)
            m = cv2.moments(c)
            out.append(Detection(m["m10"] / m["m00"], m["m01"] / m["m00"], w, h,
                                 min(1.0, area / (4 * self.min_area))))
        return out


class HogPeople:
    """OpenCV's HOG + linear SVM people detector (trained on upright pedestrians: useful for a
    side or oblique camera, weak on a true overhead view)."""

    def __init__(self) -> None:
        if not hasattr(cv2, "HOGDescriptor_getDefaultPeopleDetector"):
            raise RuntimeError("this OpenCV build has no HOG people detector (OpenCV 5 wheels "
                               "dropped it); environment.txt pins opencv-python-headless 4.x")
        self.hog = cv2.HOGDescriptor()
        self.hog.setSVMDetector(cv2.HOGDescriptor_getDefaultPeopleDetector())

    def detect(self, frame: np.ndarray) -> list[Detection]:
        boxes, weights = self.hog.detectMultiScale(frame, winStride=(8, 8))
        return [Detection(x + w / 2, y + h / 2, w, h, float(s))
                for (x, y, w, h), s in zip(boxes, np.ravel(weights), strict=True)]


class Yolo:
    """YOLO through ultralytics — only if the user installed it and gives a local weights file
    (nothing is downloaded)."""

    def __init__(self, weights: str, conf: float = 0.3) -> None:
        from pathlib import Path

        if not Path(weights).is_file():
            raise FileNotFoundError(f"YOLO weights not found: {weights} (give a local file)")
        try:
            from ultralytics import YOLO
        except ImportError:
            raise RuntimeError("YOLO needs the optional 'ultralytics' package (AGPL), which the "
                               "base install leaves out: pip install ultralytics") from None
        self.model, self.conf = YOLO(weights), conf

    def detect(self, frame: np.ndarray) -> list[Detection]:
        res = self.model(frame, conf=self.conf, classes=[0], verbose=False)[0]
        return [Detection(float((b[0] + b[2]) / 2), float((b[1] + b[3]) / 2),
                          float(b[2] - b[0]), float(b[3] - b[1]), float(s))
                for b, s in zip(res.boxes.xyxy.tolist(), res.boxes.conf.tolist(), strict=True)]
