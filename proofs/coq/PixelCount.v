(** * PixelCount: pixel measurements of a camera of fixed attitude, in front

    The measurements of [LineCount] are bearing rays.  Here they are the
    pixels of a camera of fixed, known attitude [T] and calibration [K]
    ([H = K T], Eq. 9) moving on the z axis, and a point is measured only
    when it is in front of the camera (positive depth) at each position
    used.  For every d:

    - two catalogs give equal pixel measurements exactly when they give the
      same rays with every point in front ([pixel_same_ray],
      [same_ray_pixel]); so the d clocking angles are invariants
      ([pixel_clocks_invariant]);
    - two generic catalogs seen by the camera (each from some position)
      with the same clocking angles are joined by two equal-pixel steps
      ([pixel_chain]), so every pixel invariant is a function of the d
      angles ([pixel_invariant_factors]);
    - the range ([pixel_range]): when the optical axis is not orthogonal
      to the line ([c <> 0], [c] the third component of the third row of
      [T]) every d-tuple of points of the unit circle is reached; when it
      is orthogonal (a camera looking across the line), only the points in
      front of it are ever seen, and the range is the product of d open
      half-circles.

    This is the orbit space in the sense of [LineCount.exactly_d_invariants]
    (classes of equal pixel measurements); the count of independent
    invariants is [Count.exactly_d_independent]'s. *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common Invariant LineCount Bridge.
Open Scope R_scope.

Section FixedAttitude.

Variables (fx fy sk cx cy : R) (T : mat).
Hypotheses (Hfx : fx <> 0) (Hfy : fy <> 0) (HT : mmul (transpose T) T = I3).

Let h := homography (calibration fx fy sk cx cy) T.

(** The third row of [T] (the optical axis) and its component along the line. *)
Let t3 := row3 T.
Let c := pz t3.

Definition in_front (r : R) (p : point) : Prop := 0 < depth T r p.

(** Equal pixel measurements: from some positions [r], [r'], every point
    of both catalogs in front and the pixels equal. *)
Definition equal_pixels (P P' : catalog) : Prop :=
  exists r r', Forall2 (fun p p' => in_front r p /\ in_front r' p' /\ pixel h r p = pixel h r' p') P P'.

(** Seen by the camera: every point in front from some position. *)
Definition visible (P : catalog) : Prop := exists r, Forall (in_front r) P.

Definition pixel_invariant {A : Type} (f : catalog -> A) : Prop :=
  forall P P', generic P -> generic P' -> equal_pixels P P' -> f P = f P'.

Lemma depth_eq (r : R) (p : point) : depth T r p = dot t3 p - r * c.
Proof.
  unfold depth, t3, c. destruct T as [[m1 m2] m3].
  destruct m3 as [[? ?] ?], p as [[? ?] ?].
  unfold mat_vec, row3, dot, vsub, vscale, e_k, px, py, pz; simpl; ring.
Qed.

Lemma pz_h (v : point) : pz (mat_vec h v) = pz (mat_vec T v).
Proof.
  unfold h, homography. rewrite mat_vec_mmul.
  destruct (mat_vec T v) as [[? ?] ?].
  unfold mat_vec, calibration, row3, dot, px, py, pz; simpl; ring.
Qed.

Lemma depth_scale (r r' : R) (p q : point) (s : R) :
  meas r' q = vscale s (meas r p) -> depth T r' q = s * depth T r p.
Proof.
  intro E. unfold depth. change (vsub q (vscale r' e_k)) with (meas r' q).
  change (vsub p (vscale r e_k)) with (meas r p).
  rewrite E, mat_vec_scale. unfold vscale, pz; simpl. reflexivity.
Qed.

Lemma solve_scale (d d' u w : R) : 0 < d -> 0 < d' -> 1 / d' * w = 1 / d * u -> w = d' / d * u.
Proof.
  intros Hd Hd' E. apply (f_equal (fun t => d' * t)) in E.
  replace (d' * (1 / d' * w)) with w in E by (field; lra). rewrite E. field. lra.
Qed.

(** Equal pixels with both points in front are the same ray (Eq. 27). *)
Lemma pixel_same_ray (r r' : R) (p p' : point) :
  off_line p -> off_line p' -> in_front r p -> in_front r' p' -> pixel h r p = pixel h r' p' ->
  same_ray (meas r p) (meas r' p').
Proof.
  intros Hp Hp' Hd Hd' E. unfold in_front in *.
  destruct (invariant_from_pixel fx fy sk cx cy T r p Hfx Hfy HT Hp ltac:(lra)) as [Hl _].
  destruct (invariant_from_pixel fx fy sk cx cy T r' p' Hfx Hfy HT Hp' ltac:(lra)) as [Hl' _].
  cbv zeta in Hl, Hl'. fold h in Hl, Hl'. rewrite E, Hl' in Hl.
  exists (depth T r' p' / depth T r p). split; [apply Rdiv_lt_0_compat; assumption |].
  change (vsub p' (vscale r' e_k)) with (meas r' p') in Hl.
  change (vsub p (vscale r e_k)) with (meas r p) in Hl.
  revert Hl. destruct (meas r p) as [[u1 u2] u3], (meas r' p') as [[w1 w2] w3].
  unfold vscale, px, py, pz; simpl. intro Hl. injection Hl as E1 E2 E3.
  pose proof Hd; pose proof Hd'.
  apply point_eq; unfold px, py, pz; simpl; apply solve_scale; assumption.
Qed.

(** The same ray, the first point in front: the second is in front and
    the pixels are equal. *)
Lemma same_ray_pixel (r r' : R) (p q : point) :
  in_front r p -> same_ray (meas r p) (meas r' q) -> in_front r' q /\ pixel h r p = pixel h r' q.
Proof.
  intros Hd (s & Hs & E). split.
  - unfold in_front in *. rewrite (depth_scale r r' p q s E). nra.
  - rewrite !pixel_is_pixel_of. change (vsub q (vscale r' e_k)) with (meas r' q).
    change (vsub p (vscale r e_k)) with (meas r p). rewrite E. symmetry.
    assert (Hz : pz (mat_vec h (meas r p)) <> 0).
    { rewrite pz_h. unfold in_front, depth in Hd. change (vsub p (vscale r e_k)) with (meas r p) in Hd.
      lra. }
    exact (proj2 (pixel_scale_invariant h (meas r p) s ltac:(lra) Hz)).
Qed.

Lemma same_ray_sym (u w : point) : same_ray u w -> same_ray w u.
Proof.
  intros (s & Hs & ->). exists (/ s). split; [apply Rinv_0_lt_compat; exact Hs |].
  destruct u as [[? ?] ?]. apply point_eq; unfold vscale, px, py, pz; simpl; field; lra.
Qed.

(** ** The d clocking angles are pixel invariants *)

Lemma equal_pixels_meas (P P' : catalog) :
  generic P -> generic P' -> equal_pixels P P' -> equal_meas P P'.
Proof.
  intros HP HP' (r & r' & H). exists r, r'.
  induction H as [| p p' P0 P0' (H1 & H2 & E) _ IH]; constructor.
  - inversion HP; inversion HP'; subst. apply pixel_same_ray; assumption.
  - inversion HP; inversion HP'; subst. apply IH; assumption.
Qed.

Theorem pixel_clocks_invariant : pixel_invariant clocks.
Proof.
  intros P P' HP HP' E. apply clocks_view_invariant; [exact HP | exact HP' |].
  apply equal_pixels_meas; assumption.
Qed.

(** ** The chain, with cameras where every point is in front

    As [LineCount.clocks_chain] ([LineCount.kap], [LineCount.mid]), with
    the second camera at [a] (where both catalogs are in front) and the
    first at [D1 = a + e D], on the side of [a] towards which the depth
    grows ([e c <= 0]), so that every point in front at [a] is in front at
    [D1]. *)

Lemma good_eventually (a e : R) (p p' : point) :
  (e = 1 \/ e = -1) -> matched p p' -> exists D0, forall D, D0 < D -> good a (a + e * D) p p'.
Proof.
  intros He (Hp & Hp' & _). pose proof (lam_pos p p' Hp Hp') as Hl.
  set (K := pz p' - a - lam p p' * pz p + lam p p' * a).
  exists (Rabs K / lam p p'). intros D HD. unfold good.
  assert (HK : 0 <= Rabs K) by apply Rabs_pos.
  assert (HD0 : 0 < D).
  { assert (0 <= Rabs K / lam p p') by (unfold Rdiv; apply Rmult_le_pos; [lra | left; apply Rinv_0_lt_compat; lra]).
    lra. }
  assert (HlD : Rabs K < lam p p' * D).
  { apply (Rmult_lt_compat_l (lam p p')) in HD; [| exact Hl].
    replace (lam p p' * (Rabs K / lam p p')) with (Rabs K) in HD by (field; lra). exact HD. }
  replace (a + e * D - a) with (e * D) by ring.
  replace (pz p' - a - lam p p' * pz p + lam p p' * (a + e * D)) with (K + lam p p' * e * D)
    by (unfold K; ring).
  pose proof (Rle_abs K) as HK1. pose proof (Rle_abs (- K)) as HK2. rewrite Rabs_Ropp in HK2.
  destruct He as [-> | ->]; nra.
Qed.

Lemma good_all (a e : R) (P P' : catalog) :
  (e = 1 \/ e = -1) -> Forall2 matched P P' ->
  exists D0, forall D, D0 < D -> Forall2 (good a (a + e * D)) P P'.
Proof.
  intro He. apply (eventually_forall2 matched (fun D => good a (a + e * D))).
  intros p p' Hm. apply good_eventually; assumption.
Qed.

(** The side [e] of [a] on which the depth does not decrease. *)
Definition side_e : R := if Rle_dec 0 c then -1 else 1.

Lemma side_e_values : (side_e = 1 \/ side_e = -1) /\ side_e * c <= 0.
Proof. unfold side_e. destruct (Rle_dec 0 c); split; (left; reflexivity) || (right; reflexivity) || lra. Qed.

Lemma in_front_further (a D : R) (p : point) :
  0 <= D -> in_front a p -> in_front (a + side_e * D) p.
Proof.
  intros HD H. unfold in_front in *. rewrite depth_eq in *.
  destruct side_e_values as [_ Hs]. nra.
Qed.

(** Two generic catalogs, both in front of the camera at [a], with the
    same clocking angles: two equal-pixel steps, cameras at [a + e D] and
    at [a]. *)
Lemma pixel_chain_at (a : R) (P P' : catalog) :
  generic P -> generic P' -> clocks P = clocks P' ->
  Forall (in_front a) P -> Forall (in_front a) P' ->
  exists P1, generic P1 /\ equal_pixels P P1 /\ equal_pixels P1 P'.
Proof.
  intros HP HP' E HF HF'.
  pose proof (matched_of_clocks P P' HP HP' E) as Hm.
  destruct side_e_values as [He _].
  destruct (good_all a side_e P P' He Hm) as (D0 & HD0).
  set (D := Rmax D0 0 + 1).
  assert (HD : 0 <= D) by (unfold D; pose proof (Rmax_r D0 0); lra).
  assert (Hg : Forall2 (good a (a + side_e * D)) P P') by (apply HD0; unfold D;
                                                            pose proof (Rmax_l D0 0); lra).
  set (D1 := a + side_e * D) in *.
  assert (Hmid : exists P1, generic P1
             /\ Forall2 (fun p p1 => in_front D1 p /\ in_front D1 p1 /\ pixel h D1 p = pixel h D1 p1) P P1
             /\ Forall2 (fun p1 p' => in_front a p1 /\ in_front a p' /\ pixel h a p1 = pixel h a p') P1 P').
  { clear HP HP' E HD0. revert HF HF'.
    induction Hm as [| p p' P0 P0' Hpp' _ IH]; inversion Hg; subst; intros HF HF'.
    - exists nil. repeat split; constructor.
    - inversion HF as [| ? ? Hfp HF0]; inversion HF' as [| ? ? Hfp' HF0']; subst.
      destruct (IH ltac:(assumption) HF0 HF0') as (P1 & HG & G1 & G2).
      pose proof (kap_pos a D1 p p' (proj1 Hpp') (proj1 (proj2 Hpp')) ltac:(assumption)) as Hk.
      assert (Hf1 : in_front D1 p) by (apply in_front_further; assumption).
      destruct (same_ray_pixel D1 D1 p (mid a D1 p p') Hf1 (mid_step1 a D1 p p' Hk)) as [Hm1 Ep1].
      pose proof (mid_step2 a D1 p p' Hpp' ltac:(assumption)) as S2.
      destruct (same_ray_pixel a a p' (mid a D1 p p') Hfp' (same_ray_sym _ _ S2)) as [Hm2 Ep2].
      exists (mid a D1 p p' :: P1). repeat split; constructor; auto.
      apply mid_off_line; [exact Hk | apply Hpp']. }
  destruct Hmid as (P1 & HG & H1 & H2).
  exists P1. split; [exact HG | split].
  - exists D1, D1. exact H1.
  - exists a, a. exact H2.
Qed.

(** ** Where a catalog is seen *)

(** With [c <> 0], every catalog is in front of the camera far enough
    along the line on the side [side_e]. *)
Lemma in_front_far (X : catalog) :
  c <> 0 -> exists A0, forall A, A0 < A -> Forall (in_front (side_e * A)) X.
Proof.
  intro Hc. destruct side_e_values as [He Hs].
  assert (Hsc : 0 < - side_e * c) by (destruct He as [E | E]; rewrite E in *; lra).
  induction X as [| x X (A1 & H1)].
  - exists 0. intros; constructor.
  - exists (Rmax A1 (- dot t3 x / (- side_e * c))). intros A HA. constructor.
    + unfold in_front. rewrite depth_eq.
      pose proof (Rmax_r A1 (- dot t3 x / (- side_e * c))) as Hm.
      assert (HA' : - dot t3 x / (- side_e * c) < A) by lra.
      apply (Rmult_lt_compat_l (- side_e * c)) in HA'; [| exact Hsc].
      replace (- side_e * c * (- dot t3 x / (- side_e * c))) with (- dot t3 x) in HA'
        by (field; lra).
      replace (dot t3 x - side_e * A * c) with (dot t3 x + - side_e * c * A) by ring. lra.
    + apply H1. pose proof (Rmax_l A1 (- dot t3 x / (- side_e * c))). lra.
Qed.

Lemma visible_common (P P' : catalog) :
  visible P -> visible P' -> exists a, Forall (in_front a) P /\ Forall (in_front a) P'.
Proof.
  intros (r & HP) (r' & HP'). destruct (Req_dec c 0) as [Hc | Hc].
  - exists r. split; [exact HP |]. revert HP'. apply Forall_impl. intros p H.
    unfold in_front in *. rewrite depth_eq in *. rewrite Hc in *. lra.
  - destruct (in_front_far P Hc) as (A1 & H1). destruct (in_front_far P' Hc) as (A2 & H2).
    exists (side_e * (Rmax A1 A2 + 1)). pose proof (Rmax_l A1 A2); pose proof (Rmax_r A1 A2).
    split; [apply H1 | apply H2]; lra.
Qed.

(** For every d: two generic catalogs seen by the camera with the same
    clocking angles are joined by two equal-pixel steps. *)
Theorem pixel_chain (P P' : catalog) :
  generic P -> generic P' -> visible P -> visible P' -> clocks P = clocks P' ->
  exists P1, generic P1 /\ equal_pixels P P1 /\ equal_pixels P1 P'.
Proof.
  intros HP HP' HV HV' E. destruct (visible_common P P' HV HV') as (a & Ha & Ha').
  apply (pixel_chain_at a); assumption.
Qed.

(** ** The range of the clocking angles *)

Lemma dot_flat (u p : point) : pz u = 0 -> dot u p = px u * px p + py u * py p.
Proof. destruct u as [[? ?] ?], p as [[? ?] ?]; unfold dot, px, py, pz; simpl; intro E; rewrite E; ring. Qed.

(** The open half-circle of the angles of the points in front of a camera
    looking across the line ([c = 0]). *)
Definition in_half (cs : R * R) : Prop := 0 < px t3 * snd cs - py t3 * fst cs.

Lemma section_visible_far (C : list (R * R)) : c <> 0 -> visible (section C).
Proof.
  intro Hc. destruct (in_front_far (section C) Hc) as (A0 & H).
  exists (side_e * (A0 + 1)). apply H. lra.
Qed.

Lemma section_visible_half (C : list (R * R)) : c = 0 -> Forall in_half C -> visible (section C).
Proof.
  intros Hc HC. exists 0. induction HC as [| cs C Hcs _ IH]; constructor; [| exact IH].
  unfold in_front. rewrite depth_eq, Hc, dot_flat by exact Hc. unfold in_half in Hcs.
  destruct cs as [c0 s0]. unfold px, py; simpl in *. unfold px, py in Hcs. lra.
Qed.

Lemma clocks_in_half (P : catalog) : c = 0 -> generic P -> visible P -> Forall in_half (clocks P).
Proof.
  intros Hc HP (r & HV). induction HP as [| p P Hp HP IH]; constructor.
  - inversion HV as [| ? ? Hf _]; subst. unfold in_front in Hf. rewrite depth_eq, Hc in Hf.
    pose proof (rho_pos p Hp) as Hr. unfold in_half, clock; simpl.
    replace (px t3 * (px p / rho p) - py t3 * (- py p / rho p))
      with ((px t3 * px p + py t3 * py p) / rho p) by (field; lra).
    apply Rdiv_lt_0_compat; [| exact Hr].
    rewrite dot_flat in Hf by exact Hc. lra.
  - apply IH. inversion HV; assumption.
Qed.

(** For every d, the range: all of the product of d circles when the
    optical axis is not orthogonal to the line, the product of d open
    half-circles when it is. *)
Theorem pixel_range :
  (c <> 0 -> forall C, Forall on_circle C ->
     generic (section C) /\ visible (section C) /\ clocks (section C) = C)
  /\ (c = 0 -> forall P, generic P -> visible P -> Forall in_half (clocks P))
  /\ (c = 0 -> forall C, Forall on_circle C -> Forall in_half C ->
     generic (section C) /\ visible (section C) /\ clocks (section C) = C).
Proof.
  split; [| split].
  - intros Hc C HC. destruct (clocks_onto C HC) as [Hg Hcl].
    repeat split; [exact Hg | apply section_visible_far; exact Hc | exact Hcl].
  - intros Hc P HP HV. apply clocks_in_half; assumption.
  - intros Hc C HC HH. destruct (clocks_onto C HC) as [Hg Hcl].
    repeat split; [exact Hg | apply section_visible_half; assumption | exact Hcl].
Qed.

(** For every d: every pixel invariant of generic catalogs seen by the
    camera is a function of the d clocking angles, through a catalog that
    is seen and has the same angles. *)
Theorem pixel_invariant_factors {A : Type} (f : catalog -> A) :
  pixel_invariant f -> forall P, generic P -> visible P ->
    visible (section (clocks P)) /\ f P = f (section (clocks P)).
Proof.
  intros Hf P HP HV.
  destruct (clocks_onto (clocks P) (clocks_range P HP)) as [Hg Hc].
  assert (HVs : visible (section (clocks P))).
  { destruct (Req_dec c 0) as [H0 | H0].
    - apply section_visible_half; [exact H0 | apply clocks_in_half; assumption].
    - apply section_visible_far; exact H0. }
  split; [exact HVs |].
  destruct (pixel_chain P (section (clocks P)) HP Hg HV HVs (eq_sym Hc)) as (P1 & H1 & E1 & E2).
  transitivity (f P1); apply Hf; assumption.
Qed.

End FixedAttitude.
