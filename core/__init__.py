"""Posture core: the paper's method in plain numpy (no bpy).

Chiu et al., "Retrieval and Constraint-Based Human Posture Reconstruction from
a Single Image". One module per idea of the paper:

    body           joints, segments, root directions, camera frame  (Sec. 2.1, CONTRACT §1-2)
    figure         the user's 2D human figure, posture-figure/1      (Sec. 3.1, CONTRACT §3)
    bvh            motion-capture input: BVH reader and forward kinematics
    library        the posture library                               (Sec. 2.1)
    tables         posture tables and angle quantisation             (Sec. 2.2)
    retrieval      pivotal posture retrieval, Gaussian range search  (Sec. 3.1)
    limits         joint-angle limits                                (Sec. 3.2.1)
    physical       the physical constraint: depths and their signs   (Sec. 3.2.1)
    environmental  the environmental constraint: feet on the floor   (Sec. 3.2.2)
    perspective    a photo's perspective undone                      (beyond the paper)
    proportions    the person's segment lengths, estimated with the pose (beyond the paper)
    rerank         the candidates re-ranked by their 2D fit          (beyond the paper)
    reconstruct    the whole pipeline and posture-result/1           (Fig. 1, CONTRACT §4)
    sequence       a shot, coherent in time: reconstruct-sequence    (beyond the paper, CONTRACT §6)
    skeleton       the shot's one body, postures as its rotations    (beyond the paper)
    bvh_write      the shot as a BVH file                            (CONTRACT §6)
    retarget       rotations that pose a rig with the reconstruction (the add-on's maths)
    metrics        nRMSE, PA-MPJPE, depth-sign accuracy, angles      (CONTRACT §7)
    evaluate       the evaluation protocol                           (Sec. 4, CONTRACT §7)

and beside them: synthesis/ and builtin (the built-in library), io (checked, atomic output),
errors (BadInput), cli (the command line).
"""
