# Wheels bolted to the posts (no contact): the cheap cross-check scene.
name: rig_bolted
rig:
  variant: bolted
  harness: false
