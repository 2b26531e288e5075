(** * Count: exactly d functionally independent invariants, for every d

    Eqs. 17-20 and Sec. IV.C of McKee, Derksen and Christian (JGCD 2022)
    in the paper's own sense: the number of invariants is the number of
    functionally independent ones, i.e. the rank of their gradients at a
    generic catalog.  The camera has a known attitude and moves on the z
    axis; a catalog is a list of [d] points ([LineCount.catalog]), and a
    direction of change of a catalog is again a list of [d] vectors.

    - Upper bound ([invariant_gradient_in_span]).  Let [f] be a real
      function of catalogs that is a view invariant near a generic catalog
      [P] ([invariant_near]: equal values on generic catalogs near [P] that
      give the same rays from some camera positions [r], [r'], the relation
      [LineCount.equal_meas]), and differentiable at [P] with gradient [G]
      ([has_gradient]: every directional derivative exists and is [G . V]).
      Then [G] is a linear combination of the [d] clocking-angle gradients.
      The proof is the paper's: the orbit directions of Eqs. 17-18 (scaling
      point [i] about a camera on the line, and translating it along the
      line, each a curve of equal measurements) kill [G] point by point, so
      the part of [G] at point [i] is orthogonal to [p_i] and to [k], hence
      parallel to [k x p_i] (Eq. 22), the gradient of [theta_i].
    - Lower bound ([clock_gradients_independent]).  The [d] clocking-angle
      gradients are linearly independent at every generic catalog.
    - The bound is attained by the paper's invariants
      ([tan_clock_gradient]): where [y_i <> 0], [tan theta_i = -x_i / y_i]
      (Eq. 24) is a view invariant near [P] whose gradient is a positive
      multiple of the [i]-th clocking-angle gradient; so the hypotheses of
      the upper bound are met by real invariants (the statement is not
      vacuous), and the [d] tangents are functionally independent.

    Differentiability is Gateaux's (directional derivatives along straight
    lines, linear in the direction), which is weaker than the usual
    (Frechet) one, so the upper bound covers every invariant that is
    differentiable in the usual sense.  Only Coq's standard library is
    used ([derivable_pt_lim] of [Reals.Ranalysis]). *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common LineCount.
Open Scope R_scope.

Definition vzero : point := (0, 0, 0).

(** ** Directions of change of a catalog and their dot product *)

Fixpoint zipw (g : point -> point -> point) (A B : catalog) : catalog :=
  match A, B with
  | a :: A', b :: B' => g a b :: zipw g A' B'
  | _, _ => nil
  end.

(** The catalog [P + t V]. *)
Definition cat_line (P V : catalog) (t : R) : catalog := zipw (fun p v => vadd p (vscale t v)) P V.

(** [G . V], the sum over the [d] points of the dot products. *)
Fixpoint gdot (G V : catalog) : R :=
  match G, V with
  | g :: G', v :: V' => dot g v + gdot G' V'
  | _, _ => 0
  end.

Definition cat_zero (P : catalog) : catalog := map (fun _ => vzero) P.
Definition cat_add (A B : catalog) : catalog := zipw vadd A B.
Definition cat_scale (l : R) (A : catalog) : catalog := map (vscale l) A.

(** The direction that moves point [i] along [v] and no other point. *)
Fixpoint single (P : catalog) (i : nat) (v : point) : catalog :=
  match P, i with
  | nil, _ => nil
  | _ :: P', O => v :: cat_zero P'
  | _ :: P', S i' => vzero :: single P' i' v
  end.

(** The catalog [P] with its point [i] replaced by [g p_i]. *)
Fixpoint upd (P : catalog) (i : nat) (g : point -> point) : catalog :=
  match P, i with
  | nil, _ => nil
  | p :: P', O => g p :: P'
  | p :: P', S i' => p :: upd P' i' g
  end.

(** Differentiability at [P] with gradient [G]: along every direction [V]
    the derivative of [t |-> f (P + t V)] at [0] exists and is [G . V]. *)
Definition has_gradient (f : catalog -> R) (P G : catalog) : Prop :=
  forall V, length V = length P -> derivable_pt_lim (fun t => f (cat_line P V t)) 0 (gdot G V).

(** Closeness, coordinate by coordinate. *)
Definition close (e : R) (p q : point) : Prop :=
  Rabs (px q - px p) < e /\ Rabs (py q - py p) < e /\ Rabs (pz q - pz p) < e.

Definition near (e : R) (P Q : catalog) : Prop := Forall2 (close e) P Q.

(** A view invariant near [P]: equal values on generic catalogs near [P]
    that give equal measurements ([LineCount.equal_meas]).  Every view
    invariant in the sense of [LineCount] is one ([view_invariant_near]),
    and so is an invariant defined only near [P], as the paper's rational
    invariants are. *)
Definition invariant_near (f : catalog -> R) (P : catalog) : Prop :=
  exists e, 0 < e /\
    forall Q Q', generic Q -> generic Q' -> near e P Q -> near e P Q' -> equal_meas Q Q' ->
      f Q = f Q'.

Lemma view_invariant_near (f : catalog -> R) (P : catalog) :
  view_invariant f -> invariant_near f P.
Proof.
  intro Hf. exists 1. split; [lra |]. intros Q Q' HQ HQ' _ _ E. apply Hf; assumption.
Qed.

(** ** The d clocking-angle gradients (Eqs. 22-24)

    [theta] is the angle of [(n.i, n.j) = (-y, x)], so its gradient is
    [(-y, x, 0) / (x^2 + y^2)]: the normal [k x p] of Eq. 22 over [rho^2].
    The [i]-th clocking-angle gradient of a catalog is that vector at point
    [i] and zero at every other point. *)
Definition grad_theta (p : point) : point := vscale (/ rho2 p) (- py p, px p, 0).

Definition clock_gradient (P : catalog) (i : nat) : catalog := single P i (grad_theta (nth i P vzero)).

Definition clock_gradients (P : catalog) : list catalog := map (clock_gradient P) (seq 0 (length P)).

(** [lams_1 B_1 + ... + lams_d B_d], with [z] the zero catalog. *)
Fixpoint lincomb (z : catalog) (lams : list R) (B : list catalog) : catalog :=
  match lams, B with
  | l :: lams', b :: B' => cat_add (cat_scale l b) (lincomb z lams' B')
  | _, _ => z
  end.

Definition in_span (P G : catalog) (B : list catalog) : Prop :=
  exists lams, length lams = length B /\ G = lincomb (cat_zero P) lams B.

Definition independent (P : catalog) (B : list catalog) : Prop :=
  forall lams, length lams = length B -> lincomb (cat_zero P) lams B = cat_zero P ->
    Forall (fun l => l = 0) lams.

(** ** List lemmas *)

Lemma cat_zero_length (P : catalog) : length (cat_zero P) = length P.
Proof. apply map_length. Qed.

Lemma single_length (P : catalog) (i : nat) (v : point) : length (single P i v) = length P.
Proof.
  revert i. induction P as [| p P IH]; intros [| i]; simpl; auto.
  rewrite cat_zero_length. reflexivity.
Qed.

Lemma vadd_zero_scale (p : point) (t : R) : vadd p (vscale t vzero) = p.
Proof. destruct p as [[? ?] ?]; apply point_eq; unfold vadd, vscale, vzero, px, py, pz; simpl; ring. Qed.

Lemma cat_line_zero (P : catalog) (t : R) : cat_line P (cat_zero P) t = P.
Proof.
  unfold cat_line, cat_zero in *.
  induction P as [| p P IH]; simpl; [reflexivity |].
  rewrite IH, vadd_zero_scale. reflexivity.
Qed.

Lemma cat_line_single (P : catalog) (i : nat) (v : point) (t : R) :
  cat_line P (single P i v) t = upd P i (fun p => vadd p (vscale t v)).
Proof.
  revert i. induction P as [| p P IH]; intros [| i]; simpl; try reflexivity;
    unfold cat_line; simpl.
  - f_equal. exact (cat_line_zero P t).
  - rewrite vadd_zero_scale. f_equal. exact (IH i).
Qed.

Lemma dot_zero_r (g : point) : dot g vzero = 0.
Proof. unfold dot, vzero, px, py, pz; simpl; ring. Qed.

Lemma dot_zero_l (g : point) : dot vzero g = 0.
Proof. unfold dot, vzero, px, py, pz; simpl; ring. Qed.

Lemma gdot_zero (G P : catalog) : gdot G (cat_zero P) = 0.
Proof.
  revert P. induction G as [| g G IH]; intros [| p P]; simpl; try reflexivity.
  rewrite dot_zero_r, IH. ring.
Qed.

Lemma gdot_single (G P : catalog) (i : nat) (v : point) :
  gdot G (single P i v) = dot (nth i G vzero) v \/ (length P <= i)%nat.
Proof.
  revert G i. induction P as [| p P IH]; intros G i.
  - right. simpl. lia.
  - destruct G as [| g G], i as [| i]; simpl.
    + left. rewrite dot_zero_l. reflexivity.
    + left. rewrite dot_zero_l. reflexivity.
    + left. rewrite gdot_zero. ring.
    + destruct (IH G i) as [E | E]; [left | right; lia].
      rewrite dot_zero_r, E. ring.
Qed.

Lemma gdot_single_lt (G P : catalog) (i : nat) (v : point) :
  (i < length P)%nat -> gdot G (single P i v) = dot (nth i G vzero) v.
Proof. intro Hi. destruct (gdot_single G P i v) as [E | E]; [exact E | lia]. Qed.

Lemma gdot_comm (A B : catalog) : gdot A B = gdot B A.
Proof.
  revert B. induction A as [| a A IH]; intros [| b B]; simpl; try reflexivity.
  rewrite IH. f_equal. unfold dot; ring.
Qed.

Lemma nth_upd (P : catalog) (i : nat) (g : point -> point) :
  (i < length P)%nat -> nth i (upd P i g) vzero = g (nth i P vzero).
Proof.
  revert i. induction P as [| p P IH]; intros [| i] Hi; simpl in *; try lia; auto.
  apply IH. lia.
Qed.

Lemma upd_upd (P : catalog) (i : nat) (g h : point -> point) :
  upd (upd P i g) i h = upd P i (fun p => h (g p)).
Proof.
  revert i. induction P as [| p P IH]; intros [| i]; simpl; try reflexivity.
  rewrite IH. reflexivity.
Qed.

Lemma upd_ext_at (P : catalog) (i : nat) (g h : point -> point) :
  g (nth i P vzero) = h (nth i P vzero) -> upd P i g = upd P i h.
Proof.
  revert i. induction P as [| p P IH]; intros [| i] E; simpl in *; try reflexivity.
  - rewrite E. reflexivity.
  - rewrite (IH i E). reflexivity.
Qed.

Lemma generic_upd (P : catalog) (i : nat) (g : point -> point) :
  generic P -> off_line (g (nth i P vzero)) -> generic (upd P i g).
Proof.
  revert i. induction P as [| p P IH]; intros [| i] HP Hg; simpl in *; try constructor;
    inversion HP as [| ? ? Hp HP']; subst; auto.
  apply IH; assumption.
Qed.

Lemma near_refl (e : R) (P : catalog) : 0 < e -> near e P P.
Proof.
  intro He. induction P as [| p P IH]; constructor; auto.
  unfold close. rewrite !Rminus_diag_eq, Rabs_R0 by reflexivity. lra.
Qed.

Lemma near_upd (e : R) (P : catalog) (i : nat) (g : point -> point) :
  0 < e -> close e (nth i P vzero) (g (nth i P vzero)) -> near e P (upd P i g).
Proof.
  intros He. unfold near. revert i.
  induction P as [| p P IH]; intros [| i] Hc; simpl in *; constructor.
  - exact Hc.
  - apply near_refl; exact He.
  - unfold close. rewrite !Rminus_diag_eq, Rabs_R0 by reflexivity. lra.
  - apply IH. exact Hc.
Qed.

Lemma same_ray_refl (u : point) : same_ray u u.
Proof.
  exists 1. split; [lra |]. destruct u as [[? ?] ?].
  apply point_eq; unfold vscale, px, py, pz; simpl; ring.
Qed.

(** Scaling point [i] by [s > 0] about the camera at [r k] (the flow of the
    derivations of Eqs. 17-18) keeps every measurement from [r k]. *)
Definition scale_about (r s : R) (p : point) : point :=
  vadd (vscale r e_k) (vscale s (vsub p (vscale r e_k))).

Lemma equal_meas_upd (P : catalog) (i : nat) (r s : R) :
  0 < s -> equal_meas P (upd P i (scale_about r s)).
Proof.
  intro Hs. exists r, r.
  assert (Hrefl : forall Q : catalog, Forall2 (fun p p' => same_ray (meas r p) (meas r p')) Q Q).
  { induction Q; constructor; auto using same_ray_refl. }
  revert i. induction P as [| p P IH]; intros [| i]; simpl; constructor; auto using same_ray_refl.
  exists s. split; [exact Hs |]. destruct p as [[? ?] ?].
  apply point_eq; unfold meas, scale_about, vadd, vsub, vscale, e_k, px, py, pz; simpl; ring.
Qed.

Lemma off_line_scale (s : R) (p : point) : s <> 0 -> off_line p -> off_line (vscale s p).
Proof.
  intros Hs Hp. apply off_line_rho2. apply off_line_rho2 in Hp. revert Hp.
  destruct p as [[x y] z]; unfold rho2, vscale, px, py; simpl. intro H.
  replace (s * x * (s * x) + s * y * (s * y)) with ((s * s) * (x * x + y * y)) by ring.
  apply Rmult_lt_0_compat; [| exact H]. nra.
Qed.

Lemma off_line_translate (t : R) (p : point) : off_line p -> off_line (vadd p (vscale t e_k)).
Proof.
  intro Hp. apply off_line_rho2. apply off_line_rho2 in Hp. revert Hp.
  destruct p as [[x y] z]; unfold rho2, vadd, vscale, e_k, px, py; simpl. intro H. lra.
Qed.

(** ** A derivative along a locally constant curve is zero *)

Lemma derivable_pt_lim_ext (g h : R -> R) (x l : R) :
  (forall t, g t = h t) -> derivable_pt_lim g x l -> derivable_pt_lim h x l.
Proof.
  intros E H eps Heps. destruct (H eps Heps) as (delta & Hd). exists delta.
  intros u Hu Hlt. rewrite <- !E. apply Hd; assumption.
Qed.

Lemma deriv_locally_constant (g : R -> R) (eta l : R) :
  0 < eta -> (forall t, Rabs t < eta -> g t = g 0) -> derivable_pt_lim g 0 l -> l = 0.
Proof.
  intros Heta Hc H. destruct (Req_dec l 0) as [E | E]; [exact E | exfalso].
  assert (Hl : 0 < Rabs l / 2) by (pose proof (Rabs_pos_lt l E); lra).
  destruct (H _ Hl) as (delta & Hd).
  set (u := Rmin delta eta / 2).
  assert (Hm : 0 < Rmin delta eta) by (apply Rmin_pos; [apply cond_pos | exact Heta]).
  assert (Hu : 0 < u) by (unfold u; lra).
  assert (Hau : Rabs u = u) by (apply Rabs_right; lra).
  specialize (Hd u ltac:(lra)).
  rewrite Hau in Hd. rewrite Rplus_0_l, Hc in Hd.
  - replace ((g 0 - g 0) / u - l) with (- l) in Hd by (field; lra).
    rewrite Rabs_Ropp in Hd.
    assert (Hud : u < delta) by (pose proof (Rmin_l delta eta); unfold u; lra).
    specialize (Hd Hud). lra.
  - rewrite Hau. pose proof (Rmin_r delta eta). unfold u. lra.
Qed.

(** Closeness of a scaled point, for scales near 1. *)
Lemma scaled_close (e : R) (p : point) :
  0 < e -> exists eta, 0 < eta /\ forall t, Rabs t < eta -> close e p (vscale (1 + t) p).
Proof.
  intro He. destruct p as [[x y] z].
  set (N := 1 + Rabs x + Rabs y + Rabs z).
  assert (HN : 1 <= N) by (unfold N; pose proof (Rabs_pos x); pose proof (Rabs_pos y);
                           pose proof (Rabs_pos z); lra).
  exists (e / N). split; [apply Rdiv_lt_0_compat; lra |]. intros t Ht.
  assert (Hk : forall w, Rabs w <= N -> Rabs ((1 + t) * w - w) < e).
  { intros w Hw. replace ((1 + t) * w - w) with (t * w) by ring. rewrite Rabs_mult.
    pose proof (Rabs_pos t); pose proof (Rabs_pos w).
    apply Rle_lt_trans with (Rabs t * N); [apply Rmult_le_compat_l; lra |].
    apply (Rmult_lt_compat_r N) in Ht; [| lra].
    replace (e / N * N) with e in Ht by (field; lra). exact Ht. }
  unfold close, vscale, px, py, pz; simpl.
  pose proof (Rabs_pos x); pose proof (Rabs_pos y); pose proof (Rabs_pos z).
  repeat split; apply Hk; unfold N; lra.
Qed.

(** ** The upper bound, point by point *)

Lemma generic_nth_any (P : catalog) (i : nat) :
  generic P -> (i < length P)%nat -> off_line (nth i P vzero).
Proof.
  intro HP. revert i. induction HP as [| q Q Hq _ IH]; intros [| j] Hj; simpl in *; try lia; auto.
  apply IH. lia.
Qed.

Section OnePoint.

Variables (f : catalog -> R) (P G : catalog) (i : nat).
Hypotheses (Hf : invariant_near f P) (HP : generic P) (Hg : has_gradient f P G)
           (Hi : (i < length P)%nat).

Let p := nth i P vzero.

Lemma generic_nth : off_line p.
Proof. apply generic_nth_any; assumption. Qed.

(** A direction [v] of point [i] along which [f] is constant near [P] is
    orthogonal to the part of [G] at point [i]. *)
Lemma killed_if_constant (v : point) (eta : R) :
  0 < eta -> (forall t, Rabs t < eta -> f (upd P i (fun q => vadd q (vscale t v))) = f P) ->
  dot (nth i G vzero) v = 0.
Proof.
  intros Heta Hc.
  assert (Hv : length (single P i v) = length P) by apply single_length.
  pose proof (Hg (single P i v) Hv) as Hd.
  rewrite gdot_single_lt in Hd by exact Hi.
  apply (deriv_locally_constant (fun t => f (cat_line P (single P i v) t)) eta);
    [exact Heta | | exact Hd].
  intros t Ht. simpl. rewrite !cat_line_single, (Hc t Ht), (Hc 0); [reflexivity |].
  rewrite Rabs_R0. exact Heta.
Qed.

(** Eq. 17: scaling point [i] about the camera at the origin. *)
Lemma gradient_kills_scaling : dot (nth i G vzero) p = 0.
Proof.
  destruct Hf as (e & He & Hinv).
  destruct (scaled_close e p He) as (eta & Heta & Hclose).
  set (eta' := Rmin eta 1).
  assert (Heta' : 0 < eta') by (apply Rmin_pos; lra).
  apply (killed_if_constant p eta' Heta').
  { intros t Ht.
    assert (Ht1 : Rabs t < eta) by (pose proof (Rmin_l eta 1); unfold eta' in Ht; lra).
    assert (Ht2 : 0 < 1 + t).
    { pose proof (Rmin_r eta 1). unfold eta' in Ht. apply Rabs_def2 in Ht. lra. }
    assert (E : upd P i (fun q => vadd q (vscale t p)) = upd P i (scale_about 0 (1 + t))).
    { apply upd_ext_at. fold p. destruct p as [[? ?] ?].
      apply point_eq; unfold scale_about, vadd, vsub, vscale, e_k, px, py, pz; simpl; ring. }
    rewrite E. symmetry. apply Hinv.
    - exact HP.
    - apply generic_upd; [exact HP |]. fold p.
      replace (scale_about 0 (1 + t) p) with (vscale (1 + t) p).
      + apply off_line_scale; [lra | apply generic_nth].
      + destruct p as [[? ?] ?].
        apply point_eq; unfold scale_about, vadd, vsub, vscale, e_k, px, py, pz; simpl; ring.
    - apply near_refl; exact He.
    - apply near_upd; [exact He |]. fold p.
      replace (scale_about 0 (1 + t) p) with (vscale (1 + t) p); [apply Hclose; exact Ht1 |].
      destruct p as [[? ?] ?].
      apply point_eq; unfold scale_about, vadd, vsub, vscale, e_k, px, py, pz; simpl; ring.
    - apply equal_meas_upd. exact Ht2. }
Qed.

(** Eq. 18: translating point [i] along the line (two equal-measurement
    steps: scale by [1 + t] about the camera at the origin, then by
    [1 / (1 + t)] about the camera at [(1 + t) k]). *)
Lemma gradient_kills_translation : dot (nth i G vzero) e_k = 0.
Proof.
  destruct Hf as (e & He & Hinv).
  destruct (scaled_close e p He) as (eta & Heta & Hclose).
  set (eta' := Rmin (Rmin eta 1) e).
  assert (Heta' : 0 < eta') by (apply Rmin_pos; [apply Rmin_pos |]; lra).
  apply (killed_if_constant e_k eta' Heta').
  { intros t Ht.
    pose proof (Rmin_l (Rmin eta 1) e); pose proof (Rmin_r (Rmin eta 1) e).
    pose proof (Rmin_l eta 1); pose proof (Rmin_r eta 1).
    assert (Ht1 : Rabs t < eta) by (unfold eta' in Ht; lra).
    assert (Hte : Rabs t < e) by (unfold eta' in Ht; lra).
    assert (Ht2 : 0 < 1 + t) by (unfold eta' in Ht; apply Rabs_def2 in Ht; lra).
    set (Q1 := upd P i (scale_about 0 (1 + t))).
    assert (EQ1 : scale_about 0 (1 + t) p = vscale (1 + t) p).
    { destruct p as [[? ?] ?].
      apply point_eq; unfold scale_about, vadd, vsub, vscale, e_k, px, py, pz; simpl; ring. }
    assert (E : upd P i (fun q => vadd q (vscale t e_k))
                = upd Q1 i (scale_about (1 + t) (/ (1 + t)))).
    { unfold Q1. rewrite upd_upd. apply upd_ext_at. fold p. rewrite EQ1. destruct p as [[? ?] ?].
      apply point_eq; unfold scale_about, vadd, vsub, vscale, e_k, px, py, pz; simpl;
        field; lra. }
    assert (HQ1 : generic Q1).
    { apply generic_upd; [exact HP |]. fold p. rewrite EQ1.
      apply off_line_scale; [lra | apply generic_nth]. }
    assert (HN1 : near e P Q1).
    { apply near_upd; [exact He |]. fold p. rewrite EQ1. apply Hclose; exact Ht1. }
    assert (Hgen2 : generic (upd P i (fun q => vadd q (vscale t e_k)))).
    { apply generic_upd; [exact HP |]. apply off_line_translate, generic_nth. }
    assert (Hnear2 : near e P (upd P i (fun q => vadd q (vscale t e_k)))).
    { apply near_upd; [exact He |]. fold p. destruct p as [[x y] z].
      unfold close, vadd, vscale, e_k, px, py, pz; simpl.
      replace (x + t * 0 - x) with 0 by ring. replace (y + t * 0 - y) with 0 by ring.
      replace (z + t * 1 - z) with t by ring. rewrite Rabs_R0. lra. }
    transitivity (f Q1).
    - rewrite E. symmetry. rewrite <- E in *. apply Hinv; auto.
      rewrite E. apply equal_meas_upd. apply Rinv_0_lt_compat. exact Ht2.
    - symmetry. apply Hinv; auto; [apply near_refl; exact He |].
      apply equal_meas_upd. exact Ht2. }
Qed.

(** Hence the part of [G] at point [i] is a multiple of [grad_theta p_i]. *)
Lemma gradient_point_parallel : exists l, nth i G vzero = vscale l (grad_theta p).
Proof.
  pose proof gradient_kills_scaling as H1. pose proof gradient_kills_translation as H2.
  pose proof generic_nth as Hp. apply off_line_rho2 in Hp.
  destruct (nth i G vzero) as [[a b] c].
  destruct p as [[x y] z].
  unfold dot, e_k, px, py, pz in H1, H2; simpl in H1, H2.
  unfold rho2, px, py in Hp; simpl in Hp.
  exists (- a * y + b * x).
  unfold grad_theta, rho2, vscale, px, py, pz; simpl.
  assert (Hc : c = 0) by lra. subst c.
  assert (Hxy : a * x = - (b * y)) by lra.
  assert (Hn : x * x + y * y <> 0) by lra.
  apply point_eq; unfold px, py, pz; simpl.
  - replace ((- a * y + b * x) * (/ (x * x + y * y) * - y))
      with ((a * y * y - y * (b * x)) / (x * x + y * y)) by (field; exact Hn).
    replace (a * y * y - y * (b * x)) with (a * y * y - (b * y) * x) by ring.
    replace (b * y) with (- (a * x)) by lra. field; exact Hn.
  - replace ((- a * y + b * x) * (/ (x * x + y * y) * x))
      with ((- y * (a * x) + b * x * x) / (x * x + y * y)) by (field; exact Hn).
    rewrite Hxy. field; exact Hn.
  - ring.
Qed.

End OnePoint.

(** ** The span of the d clocking-angle gradients *)

Lemma clock_gradients_length (P : catalog) : length (clock_gradients P) = length P.
Proof. unfold clock_gradients. rewrite map_length, seq_length. reflexivity. Qed.

Lemma clock_gradients_cons (p : point) (P : catalog) :
  clock_gradients (p :: P) = (grad_theta p :: cat_zero P) :: map (cons vzero) (clock_gradients P).
Proof.
  unfold clock_gradients. simpl length.
  replace (seq 0 (S (length P))) with (0%nat :: map S (seq 0 (length P)))
    by (rewrite seq_shift; reflexivity).
  rewrite map_cons, !map_map. reflexivity.
Qed.

Lemma nth_clock_gradients (P : catalog) (i : nat) :
  (i < length P)%nat -> nth i (clock_gradients P) nil = clock_gradient P i.
Proof.
  intro Hi. unfold clock_gradients.
  rewrite nth_indep with (d' := clock_gradient P 0) by (rewrite map_length, seq_length; exact Hi).
  rewrite map_nth, seq_nth by exact Hi. reflexivity.
Qed.

Lemma vadd_scale_zero (l : R) (x : point) : vadd (vscale l vzero) x = x.
Proof. destruct x as [[? ?] ?]; apply point_eq; unfold vadd, vscale, vzero, px, py, pz; simpl; ring. Qed.

Lemma vadd_zero_r (x : point) : vadd x vzero = x.
Proof. destruct x as [[? ?] ?]; apply point_eq; unfold vadd, vzero, px, py, pz; simpl; ring. Qed.

Lemma cat_add_scale_zero (l : R) (P X : catalog) :
  length X = length P -> cat_add (cat_scale l (cat_zero P)) X = X.
Proof.
  revert X. induction P as [| p P IH]; intros [| x X] E; simpl in *; try discriminate; auto.
  unfold cat_add in *; simpl. rewrite vadd_scale_zero. f_equal. apply IH. lia.
Qed.

Lemma lincomb_cons0 (z : catalog) (lams : list R) (B : list catalog) :
  lincomb (vzero :: z) lams (map (cons vzero) B) = vzero :: lincomb z lams B.
Proof.
  revert B. induction lams as [| l lams IH]; intros [| b B]; simpl; try reflexivity.
  rewrite IH. unfold cat_add, cat_scale; simpl. rewrite vadd_scale_zero. reflexivity.
Qed.

Lemma lincomb_clock_length (P : catalog) (lams : list R) :
  length (lincomb (cat_zero P) lams (clock_gradients P)) = length P.
Proof.
  revert lams. induction P as [| p P IH]; intros [| l lams].
  - reflexivity.
  - reflexivity.
  - apply cat_zero_length.
  - rewrite clock_gradients_cons. simpl lincomb. change (cat_zero (p :: P)) with (vzero :: cat_zero P).
    rewrite lincomb_cons0. unfold cat_add, cat_scale; simpl.
    fold (cat_scale l (cat_zero P)). fold (cat_add (cat_scale l (cat_zero P)) (lincomb (cat_zero P) lams (clock_gradients P))).
    rewrite cat_add_scale_zero by apply IH. rewrite IH. reflexivity.
Qed.

Lemma lincomb_clock_cons (p : point) (P : catalog) (l : R) (lams : list R) :
  lincomb (cat_zero (p :: P)) (l :: lams) (clock_gradients (p :: P))
  = vscale l (grad_theta p) :: lincomb (cat_zero P) lams (clock_gradients P).
Proof.
  rewrite clock_gradients_cons. simpl lincomb. change (cat_zero (p :: P)) with (vzero :: cat_zero P).
  rewrite lincomb_cons0. unfold cat_add, cat_scale; simpl.
  fold (cat_scale l (cat_zero P)). fold (cat_add (cat_scale l (cat_zero P)) (lincomb (cat_zero P) lams (clock_gradients P))).
  rewrite cat_add_scale_zero by apply lincomb_clock_length. rewrite vadd_zero_r. reflexivity.
Qed.

Lemma forall2_of_nth (Rel : point -> point -> Prop) (G P : catalog) :
  length G = length P -> (forall i, (i < length P)%nat -> Rel (nth i G vzero) (nth i P vzero)) ->
  Forall2 Rel G P.
Proof.
  revert P. induction G as [| g G IH]; intros [| p P] E H; simpl in *; try discriminate; constructor.
  - apply (H 0%nat). lia.
  - apply IH; [lia |]. intros i Hi. apply (H (S i)). lia.
Qed.

Lemma span_of_parallel (G P : catalog) :
  Forall2 (fun g p => exists l, g = vscale l (grad_theta p)) G P -> in_span P G (clock_gradients P).
Proof.
  intro H. induction H as [| g p G P (l & El) _ (lams & Hl & EG)].
  - exists nil. split; reflexivity.
  - exists (l :: lams). split.
    + rewrite clock_gradients_length. simpl. rewrite Hl, clock_gradients_length. reflexivity.
    + rewrite lincomb_clock_cons, <- EG, El. reflexivity.
Qed.

(** Eqs. 17-20, upper bound, for every d: the gradient of an invariant at a
    generic catalog is a combination of the d clocking-angle gradients. *)
Theorem invariant_gradient_in_span (f : catalog -> R) (P G : catalog) :
  generic P -> invariant_near f P -> has_gradient f P G -> length G = length P ->
  in_span P G (clock_gradients P).
Proof.
  intros HP Hf Hg HG. apply span_of_parallel, forall2_of_nth; [exact HG |].
  intros i Hi. apply (gradient_point_parallel f P G i); assumption.
Qed.

(** Lower bound, for every d: the d clocking-angle gradients are linearly
    independent at every generic catalog. *)
Theorem clock_gradients_independent (P : catalog) :
  generic P -> independent P (clock_gradients P).
Proof.
  intro HP. induction HP as [| p P Hp HP IH]; intros lams Hl E.
  - destruct lams; [constructor | discriminate].
  - destruct lams as [| l lams]; [discriminate |].
    rewrite lincomb_clock_cons in E. change (cat_zero (p :: P)) with (vzero :: cat_zero P) in E.
    pose proof (f_equal (@tl point) E) as E2. pose proof (f_equal (hd vzero) E) as E1.
    simpl in E1, E2. clear E.
    rewrite clock_gradients_length in Hl. simpl in Hl.
    constructor; [| apply IH; [rewrite clock_gradients_length; lia | exact E2]].
    apply off_line_rho2 in Hp. revert E1 Hp.
    destruct p as [[x y] z]. unfold grad_theta, rho2, vscale, vzero, px, py, pz; simpl.
    intros E1 Hp. injection E1 as Ex Ey _.
    set (w := / (x * x + y * y)) in *.
    assert (Hw : w * (x * x + y * y) = 1) by (unfold w; field; lra).
    assert (H0 : l * w * (x * x + y * y) = 0).
    { replace (l * w * (x * x + y * y)) with (x * (l * (w * x)) - y * (l * (w * - y))) by ring.
      rewrite Ex, Ey. ring. }
    replace l with (l * w * (x * x + y * y)) by (rewrite Rmult_assoc, Hw; ring). exact H0.
Qed.

(** ** The bound is attained: the paper's invariants (Eq. 24)

    Where [y_i <> 0], the paper's invariant [tan theta_i = -x_i / y_i]
    (Eq. 24; [Common.clock_tan]) is a view invariant near [P], and its
    gradient is [rho_i^2 / y_i^2] times the [i]-th clocking-angle
    gradient.  (The angle itself, [atan (-x_i / y_i)] up to a constant, has
    exactly the [i]-th clocking-angle gradient, but Coq's [atan] is built
    with the excluded middle, which the audit does not accept, so the
    rational form is used.) *)
Definition tan_clock (i : nat) (Q : catalog) : R := - px (nth i Q vzero) / py (nth i Q vzero).

Lemma forall2_nth_any {A B : Type} (Rel : A -> B -> Prop) (X : list A) (Y : list B) (i : nat)
      (a : A) (b : B) :
  Forall2 Rel X Y -> (i < length X)%nat -> Rel (nth i X a) (nth i Y b).
Proof.
  intro H. revert i. induction H as [| x y X Y Hxy _ IH]; intros [| i] Hi; simpl in *; try lia; auto.
  apply IH. lia.
Qed.

Lemma forall2_length {A B : Type} (Rel : A -> B -> Prop) (X : list A) (Y : list B) :
  Forall2 Rel X Y -> length X = length Y.
Proof. intro H. induction H; simpl; auto. Qed.

Lemma tan_clock_invariant_near (P : catalog) (i : nat) :
  (i < length P)%nat -> py (nth i P vzero) <> 0 -> invariant_near (tan_clock i) P.
Proof.
  intros Hi Hy. exists (Rabs (py (nth i P vzero))). split; [apply Rabs_pos_lt; exact Hy |].
  intros Q Q' _ _ HQ HQ' (r & r' & E).
  assert (HiQ : (i < length Q)%nat) by (rewrite <- (forall2_length _ _ _ HQ); exact Hi).
  assert (Hne : forall q, close (Rabs (py (nth i P vzero))) (nth i P vzero) q -> py q <> 0).
  { intros q (_ & Hq & _) E0. rewrite E0 in Hq.
    replace (0 - py (nth i P vzero)) with (- py (nth i P vzero)) in Hq by ring.
    rewrite Rabs_Ropp in Hq. lra. }
  assert (Hyq : py (nth i Q vzero) <> 0) by (apply Hne, forall2_nth_any; assumption).
  destruct (forall2_nth_any _ Q Q' i vzero vzero E HiQ) as (s & Hs & Es).
  unfold tan_clock.
  apply (f_equal px) in Es as Ex. apply (f_equal py) in Es as Ey.
  revert Ex Ey Hyq. unfold meas, vsub, vscale, e_k, px, py, pz; simpl.
  intros Ex Ey Hyq.
  assert (Ex' : fst (fst (nth i Q' vzero)) = s * fst (fst (nth i Q vzero))) by lra.
  assert (Ey' : snd (fst (nth i Q' vzero)) = s * snd (fst (nth i Q vzero))) by lra.
  rewrite Ex', Ey'. field. split; [exact Hyq | lra].
Qed.

Lemma nth_cat_line (P V : catalog) (i : nat) (t : R) :
  length V = length P -> (i < length P)%nat ->
  nth i (cat_line P V t) vzero = vadd (nth i P vzero) (vscale t (nth i V vzero)).
Proof.
  revert V i. induction P as [| p P IH]; intros [| v V] [| i] E Hi; simpl in *; try lia; auto.
  apply IH; lia.
Qed.

Lemma derivable_affine (u w : R) : derivable_pt_lim (fun t => u + t * w) 0 w.
Proof.
  intros eps Heps. exists (mkposreal 1 Rlt_0_1). intros h Hh _.
  replace ((u + (0 + h) * w - (u + 0 * w)) / h - w) with 0 by (field; exact Hh).
  rewrite Rabs_R0. exact Heps.
Qed.

Lemma cat_scale_single (l : R) (P : catalog) (i : nat) (v : point) :
  cat_scale l (single P i v) = single P i (vscale l v).
Proof.
  revert i. induction P as [| p P IH]; intros [| i]; simpl; try reflexivity.
  - f_equal. unfold cat_scale, cat_zero. rewrite map_map. apply map_ext. intro.
    apply point_eq; unfold vscale, vzero, px, py, pz; simpl; ring.
  - f_equal; [apply point_eq; unfold vscale, vzero, px, py, pz; simpl; ring | apply IH].
Qed.

(** The factor [rho_i^2 / y_i^2] between the gradient of [tan theta_i] and
    the [i]-th clocking-angle gradient. *)
Definition tan_factor (p : point) : R := rho2 p / (py p * py p).

Lemma tan_clock_gradient (P : catalog) (i : nat) :
  (i < length P)%nat -> py (nth i P vzero) <> 0 ->
  has_gradient (tan_clock i) P (cat_scale (tan_factor (nth i P vzero)) (clock_gradient P i)).
Proof.
  intros Hi Hy V HV. unfold clock_gradient. rewrite cat_scale_single.
  rewrite gdot_comm, gdot_single_lt by exact Hi.
  destruct (nth i P vzero) as [[x y] z] eqn:Ep. destruct (nth i V vzero) as [[a b] c] eqn:Ev.
  unfold py in Hy; simpl in Hy.
  assert (Hy0 : (fun t => y + t * b) 0 <> 0)
    by (cbv beta; replace (y + 0 * b) with y by ring; exact Hy).
  pose proof (derivable_pt_lim_div (fun t => - x + t * - a) (fun t => y + t * b) 0 (- a) b
                (derivable_affine _ _) (derivable_affine _ _) Hy0) as Hdiv.
  replace (dot (a, b, c) (vscale (tan_factor (x, y, z)) (grad_theta (x, y, z))))
    with ((- a * (y + 0 * b) - b * (- x + 0 * - a)) / (y + 0 * b)²).
  - eapply derivable_pt_lim_ext; [| exact Hdiv].
    intro t. unfold div_fct, tan_clock. rewrite nth_cat_line by assumption. rewrite Ep, Ev.
    unfold vadd, vscale, px, py; simpl. unfold Rdiv. ring.
  - unfold tan_factor, grad_theta, dot, vscale, rho2, Rsqr, px, py, pz; simpl.
    assert (0 < x * x + y * y) by nra.
    field. repeat split; try exact Hy; lra.
Qed.

Lemma tan_factor_pos (p : point) : py p <> 0 -> 0 < tan_factor p.
Proof.
  intro Hy. unfold tan_factor, rho2. apply Rdiv_lt_0_compat; nra.
Qed.

(** Eqs. 17-20 with Sec. IV.C, for every d, as functional independence: at
    every generic catalog [P] of [d] points, the [d] clocking-angle
    gradients are linearly independent (so the [d] clocking angles are [d]
    functionally independent invariants), and the gradient of every view
    invariant differentiable at [P] is a combination of them (so no
    invariant is functionally independent of the [d] angles): exactly [d]
    independent invariants, the paper's [n = d] of Eq. 20.  Where
    [y_i <> 0], the paper's invariant [tan theta_i = -x_i / y_i] (Eq. 24)
    meets the hypotheses, and its gradient is a positive multiple of the
    [i]-th clocking-angle gradient. *)
Theorem exactly_d_independent (P : catalog) :
  generic P ->
  length (clock_gradients P) = length P
  /\ independent P (clock_gradients P)
  /\ (forall f G, invariant_near f P -> has_gradient f P G -> length G = length P ->
        in_span P G (clock_gradients P))
  /\ (forall i, (i < length P)%nat -> py (nth i P vzero) <> 0 ->
        invariant_near (tan_clock i) P
        /\ 0 < tan_factor (nth i P vzero)
        /\ has_gradient (tan_clock i) P
             (cat_scale (tan_factor (nth i P vzero)) (nth i (clock_gradients P) nil))).
Proof.
  intro HP. split; [apply clock_gradients_length | split; [apply clock_gradients_independent; exact HP | split]].
  - intros f G Hf Hg HG. apply (invariant_gradient_in_span f); assumption.
  - intros i Hi Hy. rewrite nth_clock_gradients by exact Hi. split; [| split].
    + apply tan_clock_invariant_near; assumption.
    + apply tan_factor_pos; exact Hy.
    + apply tan_clock_gradient; assumption.
Qed.
