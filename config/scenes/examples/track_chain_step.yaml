# A chain of 10 track shoes (config/track.yaml) dropped flat from 20 mm onto a 50 mm step:
# it drapes over the edge (docs/track.md, test/track/test_chain_drop.py).
name: track_chain_step
track_chain:
  shoes: 10
  start: 0.0
  terrain: {profile: step, at: 0.76, height: 0.05}
