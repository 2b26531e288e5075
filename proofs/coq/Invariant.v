(** * Invariant: the clocking angle from the catalog, the bearing and the pixel

    Item 1 of the development: Eqs. 22-27 of McKee, Derksen and Christian
    (JGCD 2022).  A camera of known attitude moves on a line; the clocking
    angle of a point about that line, computed from the catalog (Eq. 24),
    from a bearing of any positive scale (Eq. 26) or from a pixel through
    [H^-1] (Eq. 27), is the same. *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common.
Open Scope R_scope.

(** ** The line of motion is the z axis (Eqs. 22-26) *)

(** The bearing from a camera at [r k] to [p], with an arbitrary scale [s]
    (Eq. 4: [l = s (p - r k)]). *)
Definition bearing (s r : R) (p : point) : point := vscale s (vsub p (vscale r e_k)).

(** Eqs. 22-26.  For a camera on the z axis at any position [r] and any
    bearing scale [s > 0]: the four-quadrant clocking angle from the bearing
    equals the catalog's, the pair [(n.i, n.j)] of [n = k x l] is [s] times
    the catalog pair (so it lies in the same quadrant), and the tangent from
    the bearing is the catalog's [-x/y] (Eq. 24). *)
Theorem invariant_from_bearing (s r : R) (p : point) :
  0 < s -> off_line p ->
  clock (bearing s r p) = clock p
  /\ normal_pair (bearing s r p) = (s * fst (normal_pair p), s * snd (normal_pair p))
  /\ (py p <> 0 -> - px (bearing s r p) / py (bearing s r p) = - px p / py p).
Proof.
  intros Hs Hp.
  destruct p as [[x y] z].
  unfold bearing, vscale, vsub, e_k, normal_pair, px, py, pz in *; simpl in *.
  split; [| split].
  - apply clock_scale_xy with (s := s); auto; unfold px, py; simpl; ring.
  - f_equal; ring.
  - intro Hy. field. split; lra || nra.
Qed.

(** ** A general line (the rigid change of frame)

    The line passes through [c] with unit direction [e3]; [(e1, e2, e3)] is
    an orthonormal basis (hypotheses).  Catalog coordinates about the line
    are [x = e1.(p - c)], [y = e2.(p - c)], [z = e3.(p - c)]; a bearing is
    expressed in the same basis. *)

Definition orthonormal (e1 e2 e3 : point) : Prop :=
  dot e1 e1 = 1 /\ dot e2 e2 = 1 /\ dot e3 e3 = 1
  /\ dot e1 e2 = 0 /\ dot e1 e3 = 0 /\ dot e2 e3 = 0.

Definition in_frame (e1 e2 e3 : point) (v : point) : point := (dot e1 v, dot e2 v, dot e3 v).

Definition catalog_in_frame (e1 e2 e3 c p : point) : point := in_frame e1 e2 e3 (vsub p c).

(** The bearing from a camera at [c + r e3] with scale [s]. *)
Definition line_bearing (e3 c : point) (s r : R) (p : point) : point :=
  vscale s (vsub p (vadd c (vscale r e3))).

Lemma frame_bearing_identity (e p c e3 : point) (s r : R) :
  dot e (vscale s (vsub p (vadd c (vscale r e3)))) = s * dot e (vsub p c) - s * r * dot e e3.
Proof.
  unfold dot, vscale, vsub, vadd, px, py, pz; simpl; ring.
Qed.

(** Eqs. 22-26 after the rigid change of frame: the same statement as
    [invariant_from_bearing] for a line through [c] along [e3]. *)
Theorem invariant_general_line (e1 e2 e3 c : point) (s r : R) (p : point) :
  orthonormal e1 e2 e3 -> 0 < s -> off_line (catalog_in_frame e1 e2 e3 c p) ->
  clock (in_frame e1 e2 e3 (line_bearing e3 c s r p)) = clock (catalog_in_frame e1 e2 e3 c p)
  /\ normal_pair (in_frame e1 e2 e3 (line_bearing e3 c s r p))
     = (s * fst (normal_pair (catalog_in_frame e1 e2 e3 c p)),
        s * snd (normal_pair (catalog_in_frame e1 e2 e3 c p))).
Proof.
  intros (H11 & H22 & H33 & H12 & H13 & H23) Hs Hp.
  assert (Ex : px (in_frame e1 e2 e3 (line_bearing e3 c s r p))
               = s * px (catalog_in_frame e1 e2 e3 c p)).
  { unfold in_frame, catalog_in_frame, line_bearing.
    rewrite (frame_bearing_identity e1), H13. unfold px; simpl. ring. }
  assert (Ey : py (in_frame e1 e2 e3 (line_bearing e3 c s r p))
               = s * py (catalog_in_frame e1 e2 e3 c p)).
  { unfold in_frame, catalog_in_frame, line_bearing.
    rewrite (frame_bearing_identity e2), H23. unfold py; simpl. ring. }
  split.
  - apply clock_scale_xy with (s := s); auto.
  - unfold normal_pair. rewrite Ex, Ey. simpl. f_equal; ring.
Qed.

(** ** Pixels (Eq. 27)

    A 3x3 matrix is a triple of rows. *)

Definition mat := (point * point * point)%type.

Definition row1 (m : mat) : point := fst (fst m).
Definition row2 (m : mat) : point := snd (fst m).
Definition row3 (m : mat) : point := snd m.

Definition mat_vec (m : mat) (v : point) : point := (dot (row1 m) v, dot (row2 m) v, dot (row3 m) v).

Definition transpose (m : mat) : mat :=
  ((px (row1 m), px (row2 m), px (row3 m)),
   (py (row1 m), py (row2 m), py (row3 m)),
   (pz (row1 m), pz (row2 m), pz (row3 m))).

Definition col1 (m : mat) : point := row1 (transpose m).
Definition col2 (m : mat) : point := row2 (transpose m).
Definition col3 (m : mat) : point := row3 (transpose m).

Definition mmul (a b : mat) : mat :=
  ((dot (row1 a) (col1 b), dot (row1 a) (col2 b), dot (row1 a) (col3 b)),
   (dot (row2 a) (col1 b), dot (row2 a) (col2 b), dot (row2 a) (col3 b)),
   (dot (row3 a) (col1 b), dot (row3 a) (col2 b), dot (row3 a) (col3 b))).

Definition I3 : mat := ((1, 0, 0), (0, 1, 0), (0, 0, 1)).

(** The camera calibration matrix [K] (Eq. 9): focal lengths [fx], [fy],
    skew [sk], principal point [(cx, cy)]; and its inverse. *)
Definition calibration (fx fy sk cx cy : R) : mat := ((fx, sk, cx), (0, fy, cy), (0, 0, 1)).

Definition calibration_inv (fx fy sk cx cy : R) : mat :=
  ((1 / fx, - sk / (fx * fy), (sk * cy - cx * fy) / (fx * fy)),
   (0, 1 / fy, - cy / fy),
   (0, 0, 1)).

Lemma mat_vec_mmul (a b : mat) (v : point) : mat_vec (mmul a b) v = mat_vec a (mat_vec b v).
Proof.
  destruct a as [[a1 a2] a3], b as [[b1 b2] b3].
  destruct a1 as [[? ?] ?], a2 as [[? ?] ?], a3 as [[? ?] ?].
  destruct b1 as [[? ?] ?], b2 as [[? ?] ?], b3 as [[? ?] ?], v as [[? ?] ?].
  unfold mat_vec, mmul, col1, col2, col3, transpose, row1, row2, row3, dot, px, py, pz; simpl.
  f_equal; [f_equal|]; ring.
Qed.

Lemma mat_vec_I3 (v : point) : mat_vec I3 v = v.
Proof.
  destruct v as [[? ?] ?]; unfold mat_vec, I3, row1, row2, row3, dot, px, py, pz; simpl.
  f_equal; [f_equal|]; ring.
Qed.

Lemma calibration_inv_left (fx fy sk cx cy : R) (v : point) :
  fx <> 0 -> fy <> 0 ->
  mat_vec (calibration_inv fx fy sk cx cy) (mat_vec (calibration fx fy sk cx cy) v) = v.
Proof.
  intros Hx Hy. destruct v as [[? ?] ?].
  unfold mat_vec, calibration, calibration_inv, row1, row2, row3, dot, px, py, pz; simpl.
  f_equal; [f_equal|]; field; auto.
Qed.

(** [H = K T] (Eq. 9) and [H^-1 = T^T K^-1]. *)
Definition homography (k t : mat) : mat := mmul k t.
Definition homography_inv (kinv t : mat) : mat := mmul (transpose t) kinv.

(** With [T^T T = I], [T^T K^-1] is a left inverse of [K T]. *)
Lemma homography_inv_left (fx fy sk cx cy : R) (t : mat) (v : point) :
  fx <> 0 -> fy <> 0 -> mmul (transpose t) t = I3 ->
  mat_vec (homography_inv (calibration_inv fx fy sk cx cy) t)
    (mat_vec (homography (calibration fx fy sk cx cy) t) v) = v.
Proof.
  intros Hx Hy Ht. unfold homography, homography_inv.
  rewrite !mat_vec_mmul, calibration_inv_left by assumption.
  rewrite <- mat_vec_mmul, Ht. apply mat_vec_I3.
Qed.

(** The depth of [p] in the camera frame: the third component of
    [T (p - r k)]; the point is in front of the camera when it is positive. *)
Definition depth (t : mat) (r : R) (p : point) : R := pz (mat_vec t (vsub p (vscale r e_k))).

(** The homogeneous pixel [ubar = (u, v, 1)] with [ubar ~ H (p - r k)] (Eq. 9). *)
Definition pixel (h : mat) (r : R) (p : point) : point :=
  let w := mat_vec h (vsub p (vscale r e_k)) in vscale (1 / pz w) w.

Lemma clock_scale_neg (p q : point) (s : R) :
  s < 0 -> off_line p -> px q = s * px p -> py q = s * py p ->
  clock q = (- fst (clock p), - snd (clock p)).
Proof.
  intros Hs Hp Hx Hy.
  pose proof (rho_pos p Hp) as Hr.
  assert (Hrq : rho q = (- s) * rho p).
  { unfold rho, rho2. rewrite Hx, Hy.
    replace (s * px p * (s * px p) + s * py p * (s * py p))
      with (- s * px p * (- s * px p) + - s * py p * (- s * py p)) by ring.
    apply rho_scale; lra. }
  unfold clock. rewrite Hrq, Hx, Hy. simpl. f_equal; field; lra.
Qed.

Lemma clock_nonzero (p : point) : off_line p -> clock p <> (- fst (clock p), - snd (clock p)).
Proof.
  intros Hp E. pose proof (clock_on_circle p Hp) as Hc.
  destruct (clock p) as [c1 c2]; unfold on_circle in Hc; simpl in *.
  injection E as E1 E2. nra.
Qed.

(** Eq. 27.  With [H = K T], [K] a calibration matrix with [fx, fy <> 0]
    and [T^T T = I], the vector [H^-1 ubar] computed from the pixel is
    [1/depth] times the bearing [p - r k]; the tangent from the pixel is the
    catalog's [-x/y]; and the four-quadrant clocking angle from the pixel
    equals the catalog's exactly when the point is in front of the camera. *)
Theorem invariant_from_pixel (fx fy sk cx cy : R) (t : mat) (r : R) (p : point) :
  fx <> 0 -> fy <> 0 -> mmul (transpose t) t = I3 -> off_line p -> depth t r p <> 0 ->
  let h := homography (calibration fx fy sk cx cy) t in
  let hinv := homography_inv (calibration_inv fx fy sk cx cy) t in
  let l := mat_vec hinv (pixel h r p) in
  l = vscale (1 / depth t r p) (vsub p (vscale r e_k))
  /\ (py p <> 0 -> - px l / py l = - px p / py p)
  /\ (clock l = clock p <-> 0 < depth t r p).
Proof.
  intros Hx Hy Ht Hp Hd h hinv l.
  assert (Hw : pz (mat_vec h (vsub p (vscale r e_k))) = depth t r p).
  { unfold h, homography, depth. rewrite mat_vec_mmul.
    destruct (mat_vec t (vsub p (vscale r e_k))) as [[? ?] ?].
    unfold mat_vec, calibration, row3, dot, px, py, pz; simpl; ring. }
  assert (Hl : l = vscale (1 / depth t r p) (vsub p (vscale r e_k))).
  { unfold l, pixel. rewrite Hw.
    set (v := vsub p (vscale r e_k)).
    set (w := mat_vec h v).
    assert (Hlin : forall (m : mat) (a : R) (u : point),
               mat_vec m (vscale a u) = vscale a (mat_vec m u)).
    { intros [[m1 m2] m3] a [[u1 u2] u3].
      unfold mat_vec, vscale, row1, row2, row3, dot, px, py, pz; simpl.
      f_equal; [f_equal|]; ring. }
    rewrite Hlin. unfold w, hinv, h. rewrite homography_inv_left by assumption. reflexivity. }
  assert (Lx : px l = (1 / depth t r p) * px p).
  { rewrite Hl; unfold vscale, vsub, e_k, px, py, pz; simpl; ring. }
  assert (Ly : py l = (1 / depth t r p) * py p).
  { rewrite Hl; unfold vscale, vsub, e_k, px, py, pz; simpl; ring. }
  split; [exact Hl | split].
  - intro Hpy. rewrite Lx, Ly. field. split; auto.
  - split.
    + intro Hc. destruct (Rlt_dec 0 (depth t r p)) as [Hpos|Hneg]; [exact Hpos|].
      exfalso. assert (Hn : 1 / depth t r p < 0).
      { assert (depth t r p < 0) by lra. unfold Rdiv; rewrite Rmult_1_l.
        apply Rinv_lt_0_compat; assumption. }
      apply (clock_nonzero p Hp). rewrite <- Hc at 1.
      apply clock_scale_neg with (s := 1 / depth t r p); assumption.
    + intro Hpos. apply clock_scale_xy with (s := 1 / depth t r p); auto.
      unfold Rdiv; rewrite Rmult_1_l; apply Rinv_0_lt_compat; exact Hpos.
Qed.
