"""Point-polygon penalty contact with asperity friction (paper section 4)."""
from .friction import asperity_1d, asperity_3, asperity_vec
from .geometry import (N_TAGS, TAG_PLATE, TAG_RAIL, TAG_STOP, PanGeometry, PolySurface, cylinder_stop,
                       dishpan, make_surface, merge, patch_points, plate, profile_strips, side_rail,
                       wheel_points, wheel_tread)
from .kernel import (CAND_CAP, CNT_CAND, CNT_FULL, CNT_OVERFLOW, CNT_SEARCHES, CNT_TESTS, CNT_VISITS, SKIN,
                     ContactModel, ContactState, build_contact_model, candidates, contact_pass, empty_contact,
                     find_contacts, init_contact_state, make_contact)
from .normal import normal_force, strip_depth, strip_normal_force
from .params import patch_parameters, wheel_pan_parameters
from .timestep import contact_dt_limit
