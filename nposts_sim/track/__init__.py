"""The track (issue 18, docs/track.md): terrain profiles and the segmented shoe chain, built
as the `track_chain:` scene expansion (a scene plug-in: the scene package imports none of it)."""
