# The Bullet SIL rig (host only). Populated by the SIL work.
