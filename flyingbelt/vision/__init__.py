"""Overhead vision: frames → people → tracks → the angle the belt should face (paper §III).

sources (camera, file, folder, synthetic) → detect (background subtraction by default; HOG;
YOLO if installed) → track (ByteTrack-style, Kalman + Hungarian) → geometry (equidistant
fisheye: pixel → angle around the belt, floor distance) → policy (nearest visitor, threshold,
idle) → ``flyingbelt.device`` at 100 Hz; ``monitor`` draws what was decided.
"""
