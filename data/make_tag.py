"""Writes data/tag36h11_0.png: AprilTag 36h11 id 0 with a white margin, for vpImageSimulator.

Layout: the tag's 8x8-cell black square (1-cell black border around the 6x6 code) with a 2-cell
white margin, 12 x 12 cells of CELL_PX pixels. In the scene the black square is 0.10 m wide, so its
corners are the paper's four points and the texture spans 0.15 m (see visp_active/TagScene.h).
Run: python data/make_tag.py  (needs opencv-python-headless).
"""
from pathlib import Path

import cv2
import numpy as np

CELL_PX = 32
TAG_CELLS = 8
MARGIN_CELLS = 2


def make_tag() -> np.ndarray:
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    # One pixel per cell, then an exact nearest-neighbour blow-up: cell edges fall on pixel edges.
    cells = cv2.aruco.generateImageMarker(dictionary, 0, TAG_CELLS, borderBits=1)
    cells = np.pad(cells, MARGIN_CELLS, constant_values=255)
    return np.kron(cells, np.ones((CELL_PX, CELL_PX), dtype=np.uint8))


if __name__ == "__main__":
    out = Path(__file__).resolve().parent / "tag36h11_0.png"
    cv2.imwrite(str(out), make_tag())
    print(f"wrote {out}")
