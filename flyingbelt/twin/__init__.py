"""The artwork's digital twin: the whole installation in simulation.

crowd (JuPedSim moves the visitors round the belts) → scene (frames with ground truth, through
``vision.synthetic``'s renderer) → perception (``vision.pipeline``: detector, tracker, the
nearest-visitor policy) → targets at 100 Hz → firmware (``device.board_model``'s bit-exact
limiter, shaper and follower, or the real virtual board) → belt (the nonlinear model driven by
the stage's angle) → metrics, video, plots and a table per strategy (``run.run_twin``).
"""
