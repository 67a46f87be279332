// Claims: how processes sharing a store compute each candidate once.
#include "store_sql.h"

#include <ctime>

#include <unistd.h>

namespace ltlens::store {

using namespace sql;

namespace {

// Claim owners are "PID@HOST#TAG" (claimOwner()).
bool ownerIsGone(const std::string& owner)
{
    const auto at = owner.find('@');
    const auto hash = owner.find('#', at == std::string::npos ? 0 : at);
    if (at == std::string::npos || hash == std::string::npos)
        return false;
    if (owner.substr(at + 1, hash - at - 1) != hostName())
        return false;
    try {
        return !processAlive(std::stoll(owner.substr(0, at)));
    } catch (const std::exception&) {
        return false;
    }
}

} // namespace

std::string claimOwner(const std::string& tag)
{
    return std::to_string(getpid()) + "@" + hostName() + "#" + tag;
}

RunStore::Claim RunStore::claim(const EvaluationContext& context, const logic::CanonicalKey& key,
                                const std::string& owner, int leaseSeconds)
{
    std::lock_guard lock(m_mutex);
    const std::string doing = "claiming a candidate";
    Transaction t(*m_db, doing);
    Statement stored(*m_db,
                     "SELECT 1 FROM evaluations WHERE context_hash = ? AND learner_hash = ? AND "
                     "target_hash = ? AND seed = ? AND candidate = ?",
                     doing);
    stored.bindContext(1, context).bind(5, key.toHex());
    if (stored.step())
        return Claim::Stored;
    const std::int64_t now = std::time(nullptr);
    Statement held(*m_db,
                   "SELECT owner, expires FROM claims WHERE context_hash = ? AND learner_hash = ? "
                   "AND target_hash = ? AND seed = ? AND candidate = ?",
                   doing);
    held.bindContext(1, context).bind(5, key.toHex());
    // A lease that ran out belongs to a process that died or hangs, and one of a process of
    // this host that is gone is as good as expired: both are taken over.
    if (held.step() && held.text(0) != owner && held.integer(1) > now && !ownerIsGone(held.text(0)))
        return Claim::Busy;
    Statement(*m_db,
              "INSERT OR REPLACE INTO claims(context_hash, learner_hash, target_hash, seed, "
              "candidate, owner, expires) VALUES(?, ?, ?, ?, ?, ?, ?)",
              doing)
        .bindContext(1, context)
        .bind(5, key.toHex())
        .bind(6, owner)
        .bind(7, now + leaseSeconds)
        .run();
    t.commit();
    return Claim::Claimed;
}

void RunStore::renewClaims(const std::string& owner, int leaseSeconds)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db, "UPDATE claims SET expires = ? WHERE owner = ?", "renewing claims")
        .bind(1, static_cast<std::int64_t>(std::time(nullptr)) + leaseSeconds)
        .bind(2, owner)
        .run();
}

void RunStore::releaseClaim(const EvaluationContext& context, const logic::CanonicalKey& key,
                            const std::string& owner)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db,
              "DELETE FROM claims WHERE context_hash = ? AND learner_hash = ? AND target_hash = ? "
              "AND seed = ? AND candidate = ? AND owner = ?",
              "releasing a claim")
        .bindContext(1, context)
        .bind(5, key.toHex())
        .bind(6, owner)
        .run();
}

void RunStore::releaseClaims(const std::string& owner)
{
    std::lock_guard lock(m_mutex);
    Statement(*m_db, "DELETE FROM claims WHERE owner = ?", "releasing claims").bind(1, owner).run();
}

} // namespace ltlens::store
