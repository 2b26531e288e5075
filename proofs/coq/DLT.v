(** * DLT: the closed-form position from identified bearings (Eqs. 28-35)

    Item 4 of the development: Sec. V of McKee, Derksen and Christian
    (JGCD 2022).  The data are [d] pairs [(p_i, l_i)] of a catalog point
    and its measured bearing, as a list, so every statement holds for every
    [d]; sums are over the list. *)

From Coq Require Import Reals Lra Psatz List.
From ViewInv Require Import Common Invariant.
Open Scope R_scope.

Definition datum := (point * point)%type.

Definition sum (f : datum -> R) (data : list datum) : R :=
  fold_right (fun x acc => f x + acc) 0 data.

(** The rows of Eq. 32: [a_i = S (l_i x p_i)] and [b_i = S (l_i x k)],
    with [S = [I 0]] (Eq. 31). *)
Definition a1 (x : datum) : R := px (cross (snd x) (fst x)).
Definition a2 (x : datum) : R := py (cross (snd x) (fst x)).
Definition b1 (x : datum) : R := px (cross (snd x) e_k).
Definition b2 (x : datum) : R := py (cross (snd x) e_k).

(** Eq. 33: numerator and denominator of the least-squares solution. *)
Definition num33 (data : list datum) : R := sum (fun x => b1 x * a1 x + b2 x * a2 x) data.
Definition den33 (data : list datum) : R := sum (fun x => b1 x * b1 x + b2 x * b2 x) data.

(** Eq. 35: [sum l^T (l k^T - k l^T) p / sum l^T B l], [B = diag(1, 1, 0)]. *)
Definition num35 (data : list datum) : R :=
  sum (fun x => dot (snd x) (snd x) * dot e_k (fst x) - dot (snd x) e_k * dot (snd x) (fst x)) data.
Definition den35 (data : list datum) : R :=
  sum (fun x => px (snd x) * px (snd x) + py (snd x) * py (snd x)) data.

Definition dlt (data : list datum) : R := num35 data / den35 data.

(** The cost minimised by Eq. 33: the squared residual of Eq. 32 at [rho]. *)
Definition cost (data : list datum) (r : R) : R :=
  sum (fun x => (a1 x - b1 x * r) * (a1 x - b1 x * r) + (a2 x - b2 x * r) * (a2 x - b2 x * r)) data.

Lemma sum_ext (f g : datum -> R) (data : list datum) :
  (forall x, f x = g x) -> sum f data = sum g data.
Proof. intro H; induction data as [| x data IH]; simpl; [reflexivity | rewrite H, IH; reflexivity]. Qed.

(** Eq. 34: the quadruple-product identities turn Eq. 33 into Eq. 35. *)
Theorem eq33_is_eq35 (data : list datum) : num33 data = num35 data /\ den33 data = den35 data.
Proof.
  split; apply sum_ext; intros [[[p1 p2] p3] [[l1 l2] l3]];
    unfold a1, a2, b1, b2, cross, dot, e_k, px, py, pz; simpl; ring.
Qed.

(** Noise-free data: every bearing is a non-zero multiple of [p_i - r k]
    (Eq. 4), for one common position [r]. *)
Definition noise_free (r : R) (data : list datum) : Prop :=
  Forall (fun x => exists s, s <> 0 /\ snd x = bearing s r (fst x)) data.

Lemma noise_free_term (r s : R) (p : point) :
  let l := bearing s r p in
  dot l l * dot e_k p - dot l e_k * dot l p = r * (px l * px l + py l * py l).
Proof.
  destruct p as [[x y] z]. unfold bearing, vscale, vsub, dot, e_k, px, py, pz; simpl. ring.
Qed.

Lemma noise_free_num (r : R) (data : list datum) :
  noise_free r data -> num35 data = r * den35 data.
Proof.
  intro H. induction H as [| [p l] data (s & _ & E) _ IH]; unfold num35, den35 in *; simpl in *.
  - ring.
  - rewrite IH, E, noise_free_term. ring.
Qed.

(** Eq. 35 returns the true position from noise-free bearings of any [d]
    identified points, whenever its denominator is non-zero. *)
Theorem dlt_exact (r : R) (data : list datum) :
  noise_free r data -> den35 data <> 0 -> dlt data = r.
Proof.
  intros H Hd. unfold dlt. rewrite (noise_free_num r data H). field. exact Hd.
Qed.

Lemma den35_nonneg (data : list datum) : 0 <= den35 data.
Proof.
  induction data as [| x data IH]; unfold den35 in *; simpl; [lra |].
  pose proof (Rle_0_sqr (px (snd x))); pose proof (Rle_0_sqr (py (snd x))).
  unfold Rsqr in *. lra.
Qed.

(** The denominator is non-zero as soon as one noise-free bearing is of a
    point off the line of motion. *)
Theorem den35_pos (r : R) (data : list datum) :
  noise_free r data -> Exists (fun x => off_line (fst x)) data -> 0 < den35 data.
Proof.
  intros H Hex. induction H as [| [p l] data (s & Hs & E) Hrest IH]; [inversion Hex |].
  unfold den35 in *; simpl in *.
  pose proof (Rle_0_sqr (px l)); pose proof (Rle_0_sqr (py l)).
  pose proof (den35_nonneg data) as Hn. unfold den35 in Hn. unfold Rsqr in *.
  inversion Hex as [? ? Hp | ? ? Hex']; subst.
  - apply off_line_rho2 in Hp. simpl in Hp.
    assert (Hl : px (bearing s r p) * px (bearing s r p) + py (bearing s r p) * py (bearing s r p)
                 = (s * s) * rho2 p).
    { destruct p as [[x y] z]; unfold bearing, vscale, vsub, e_k, rho2, px, py, pz; simpl; ring. }
    assert (0 < s * s) by (apply Rsqr_pos_lt in Hs; exact Hs).
    rewrite Hl. nra.
  - pose proof (IH Hex'). lra.
Qed.

Lemma cost_expand (data : list datum) (r : R) :
  cost data r
  = sum (fun x => a1 x * a1 x + a2 x * a2 x) data - 2 * r * num33 data + r * r * den33 data.
Proof.
  induction data as [| x data IH]; unfold cost, num33, den33 in *; simpl; [ring |].
  rewrite IH. ring.
Qed.

(** Eq. 33 is the unique minimiser of the cost of Eq. 32 when its
    denominator is non-zero: [cost rho = cost r_hat + den (rho - r_hat)^2]
    with [den > 0].  This holds for any data, noisy or not. *)
Theorem dlt_unique_minimiser (data : list datum) (rho' : R) :
  den33 data <> 0 ->
  let r_hat := num33 data / den33 data in
  cost data rho' = cost data r_hat + den33 data * (rho' - r_hat) * (rho' - r_hat)
  /\ cost data r_hat <= cost data rho'
  /\ (cost data rho' = cost data r_hat -> rho' = r_hat).
Proof.
  intros Hd r_hat.
  assert (Hpos : 0 < den33 data).
  { destruct (eq33_is_eq35 data) as [_ E]. rewrite E in *.
    pose proof (den35_nonneg data). lra. }
  assert (Hid : cost data rho' = cost data r_hat + den33 data * (rho' - r_hat) * (rho' - r_hat)).
  { rewrite !cost_expand. unfold r_hat. field. exact Hd. }
  split; [exact Hid | split].
  - rewrite Hid. pose proof (Rle_0_sqr (rho' - r_hat)). unfold Rsqr in *. nra.
  - intro E. rewrite Hid in E.
    assert (Hz : den33 data * ((rho' - r_hat) * (rho' - r_hat)) = 0) by lra.
    apply Rmult_integral in Hz. destruct Hz as [Hz | Hz]; [lra |].
    apply Rmult_integral in Hz. destruct Hz; lra.
Qed.

(** Eqs. 33-35 together: the closed form of Eq. 35 is the unique
    minimiser of the cost of Eq. 32, and returns the true position from
    noise-free bearings, for every [d]. *)
Corollary dlt_closed_form (r : R) (data : list datum) :
  den35 data <> 0 ->
  (forall rho', cost data (dlt data) <= cost data rho'
                /\ (cost data rho' = cost data (dlt data) -> rho' = dlt data))
  /\ (noise_free r data -> dlt data = r).
Proof.
  intro Hd. destruct (eq33_is_eq35 data) as [En Ed].
  assert (Hd33 : den33 data <> 0) by (rewrite Ed; exact Hd).
  assert (Hdlt : dlt data = num33 data / den33 data) by (unfold dlt; rewrite En, Ed; reflexivity).
  split.
  - intro rho'. destruct (dlt_unique_minimiser data rho' Hd33) as (_ & H1 & H2).
    rewrite Hdlt. split; assumption.
  - intro H. apply dlt_exact; assumption.
Qed.
