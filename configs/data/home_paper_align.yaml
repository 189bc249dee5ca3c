# The paper profile's walk, scenes, LiDAR and odometry drift (home_paper.yaml: 200-frame clips,
# 20 s each) in 3 + 1 clips, with images at a quarter of the paper size: the motion-alignment
# measurement of results/annotate/alignment.md registers LiDAR sweeps only, so full-size images
# would cost simulation time and change nothing it measures.
base: home_paper.yaml
name: home_paper_align
images: {scale: 0.25, format: png}
clips: {train: 3, val: 1, frames: 200}
