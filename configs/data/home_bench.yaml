# The bench profile's home dataset (docs/EXPERIMENTS.md, "The bench profile"): the quick home
# dataset grown to 32 train and 16 validation clips (each clip its own generated home; a clip's
# seeds follow its split and index, so clips 0-15 of each split are home_quick's, byte for byte,
# and no validation clip of either profile is a training clip of the other).
base: home_quick.yaml
name: home_bench
clips: {train: 32, val: 16, frames: 24}
