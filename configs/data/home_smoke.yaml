# Smoke-test home dataset: the whole main job in a minute or two (CI integration test).
# The quick home dataset (home_quick.yaml) with 1 train + 1 val clip of 4 frames and six 120 x 96
# images per frame.
base: home_quick.yaml
name: home_smoke
images: {scale: 0.125}
clips: {train: 1, val: 1, frames: 4}
